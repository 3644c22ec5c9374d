#include <cmath>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

#include "mapfix/io/obj.hpp"
#include "mapfix/io/obj_writer.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix_test.hpp"

namespace mapfix::io {
namespace {

// Every group from first_group on is a closed solid of its own.
void checkAllGroupsClosed(const SimMesh& mesh, std::size_t first_group = 0) {
  const std::vector<MeshCheck> checks = checkMeshPerGroup(mesh);
  REQUIRE(checks.size() == mesh.group_names.size());
  for (std::size_t g = first_group; g < checks.size(); ++g) {
    INFO("group " << mesh.group_names[g]);
    CHECK(checks[g].closed);
    CHECK(checks[g].boundary_edges == 0);
    CHECK(checks[g].nonmanifold_edges == 0);
    CHECK(checks[g].degenerate_triangles == 0);
  }
}

void checkMaterialsValid(const SimScene& s) {
  CHECK(s.rendered.triangle_material.size() == s.rendered.triangles.size());
  std::size_t bad = 0;
  for (std::uint16_t m : s.rendered.triangle_material) bad += m >= s.materials.size();
  CHECK(bad == 0);
}

TEST_CASE("campus: closed buildings 10-45 m tall, clutter only in the rendered mesh") {
  const SimScene s = buildCampusScene(3);
  CHECK(s.up == UpAxis::kPosZ);
  REQUIRE(s.tracker_model.group_names.size() >= 5);
  checkAllGroupsClosed(s.tracker_model);
  checkAllGroupsClosed(s.rendered);
  checkMaterialsValid(s);
  std::vector<double> top(s.tracker_model.group_names.size(), -1e9), bottom(top.size(), 1e9);
  for (std::size_t i = 0; i < s.tracker_model.vertices.size(); ++i) {
    const std::uint32_t g = s.tracker_model.vertex_group[i];
    top[g] = std::max(top[g], s.tracker_model.vertices[i].z());
    bottom[g] = std::min(bottom[g], s.tracker_model.vertices[i].z());
  }
  for (std::size_t g = 0; g < top.size(); ++g) {
    CHECK(bottom[g] == 0.0);
    CHECK(top[g] >= 10.0);
    CHECK(top[g] <= 45.0);
  }
  CHECK(*std::max_element(top.begin(), top.end()) == 45.0);
  // L-shapes have 6 walls, T and U 8: non-convex footprints are in the model.
  std::size_t max_walls = 0;
  for (const auto& p : s.tracker_model.polygons) max_walls = std::max(max_walls, p.size());
  CHECK(max_walls == 8);
  std::set<std::string> clutter;
  for (std::size_t g = s.tracker_model.group_names.size(); g < s.rendered.group_names.size(); ++g) {
    clutter.insert(s.rendered.group_names[g].substr(0, 4));
  }
  CHECK(clutter.count("tree") == 1);
  CHECK(clutter.count("car_") == 1);
  CHECK(clutter.count("grou") == 1);
  CHECK(s.rendered.triangles.size() > 5 * s.tracker_model.triangles.size());  // windows, trees
  // The rendered mesh starts with the tracker model, unchanged.
  for (std::size_t i = 0; i < s.tracker_model.vertices.size(); ++i) {
    REQUIRE(s.rendered.vertices[i] == s.tracker_model.vertices[i]);
  }
}

TEST_CASE("corridor: one closed inside surface with doors, furniture as separate closed clutter") {
  const SimScene s = buildCorridorScene(3);
  // Survey blocks: six corridor surfaces and nine rooms, all of one closed surface.
  REQUIRE(s.tracker_model.group_names.size() == 15);
  CHECK(s.tracker_model.group_names[4] == "corridor_floor");
  CHECK(s.tracker_model.group_names[14] == "room_8");
  std::vector<int> polygons_per_block(15, 0);
  for (std::uint32_t g : s.tracker_model.polygon_group) ++polygons_per_block[g];
  for (int n : polygons_per_block) CHECK(n > 0);
  const MeshCheck c = checkMesh(s.tracker_model);
  CHECK(c.closed);
  CHECK(c.boundary_edges == 0);
  checkAllGroupsClosed(s.rendered, s.tracker_model.group_names.size());
  checkMaterialsValid(s);
  double lo_z = 1e9, hi_z = -1e9, lo_x = 1e9, hi_x = -1e9;
  for (const Eigen::Vector3d& v : s.tracker_model.vertices) {
    lo_z = std::min(lo_z, v.z());
    hi_z = std::max(hi_z, v.z());
    lo_x = std::min(lo_x, v.x());
    hi_x = std::max(hi_x, v.x());
  }
  CHECK(lo_z == 0.0);
  CHECK(hi_z == doctest::Approx(2.7));
  CHECK(hi_x - lo_x >= 30.0);
  // Door heads at 2.1 m are model vertices (nine doors, four corners each at least).
  int door_heads = 0;
  for (const Eigen::Vector3d& v : s.tracker_model.vertices) door_heads += std::abs(v.z() - 2.1) < 1e-9;
  CHECK(door_heads >= 36);
  // The inside surface faces the air: every floor triangle's normal points up (+z), every
  // ceiling triangle's down.
  int up = 0, down = 0, flat = 0;
  for (const Triangle& t : s.tracker_model.triangles) {
    const Eigen::Vector3d& p0 = s.tracker_model.vertices[t.v[0]];
    const Eigen::Vector3d& p1 = s.tracker_model.vertices[t.v[1]];
    const Eigen::Vector3d& p2 = s.tracker_model.vertices[t.v[2]];
    if (p0.z() != p1.z() || p0.z() != p2.z()) continue;
    ++flat;
    const double nz = (p1 - p0).cross(p2 - p0).z();
    up += p0.z() == 0.0 && nz > 0;
    down += p0.z() > 2.0 && nz < 0;
  }
  CHECK(flat > 20);
  CHECK(up + down == flat);
}

// Largest distance of a polygon's vertices from the plane through its first three corners that
// span it best (Newell normal through the centroid).
double worstNonPlanarity(const SimMesh& m) {
  double worst = 0;
  for (const auto& loop : m.polygons) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < loop.size(); ++i) {
      n += m.vertices[loop[i]].cross(m.vertices[loop[(i + 1) % loop.size()]]);
      c += m.vertices[loop[i]];
    }
    n.normalize();
    c /= double(loop.size());
    for (std::uint32_t v : loop) worst = std::max(worst, std::abs(n.dot(m.vertices[v] - c)));
  }
  return worst;
}

// The line model the tracker gets from the written OBJ (mapfix-track reads model_perturbed.obj).
SceneData lineModelOf(const SimMesh& m) {
  SceneBuilder builder;
  LoadError error;
  REQUIRE(parseObj(formatObj(m, "test"), "test.obj", Eigen::Matrix4d::Identity(), ObjOptions{}, &builder,
                   &error));
  return builder.finish(SceneOptions{});
}

TEST_CASE("perturbed map: planes shifted and tilted by the plane sigma, faces stay planar and closed") {
  const SimScene s = buildCorridorScene(1);
  const SimMesh p = perturbMesh(s.tracker_model, 0.0, 0.04, 99);
  REQUIRE(p.vertices.size() == s.tracker_model.vertices.size());
  CHECK(checkMesh(p).closed);
  CHECK(worstNonPlanarity(p) < 1e-9);
  // Vertices move by about the plane sigma (corners meet three planes, edges two).
  double sum2 = 0;
  for (std::size_t i = 0; i < p.vertices.size(); ++i)
    sum2 += (p.vertices[i] - s.tracker_model.vertices[i]).squaredNorm();
  const double rms_m = std::sqrt(sum2 / double(p.vertices.size()));
  CHECK(rms_m > 0.04);
  CHECK(rms_m < 0.12);
  // Same seed, same map; another seed, another map.
  CHECK(perturbMesh(s.tracker_model, 0.0, 0.04, 99).vertices == p.vertices);
  CHECK(perturbMesh(s.tracker_model, 0.0, 0.04, 98).vertices != p.vertices);
}

TEST_CASE("perturbed map: each building moves and turns rigidly by the block sigma") {
  const SimScene campus = buildCampusScene(1);
  const SimMesh blocks = perturbMesh(campus.tracker_model, 0.3, 0.0, 5);
  const SimMesh& m = campus.tracker_model;
  double worst_rigid = 0, sum2 = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    sum2 += (blocks.vertices[i] - m.vertices[i]).squaredNorm();
    for (std::size_t j = i + 1; j < m.vertices.size(); ++j) {
      if (m.vertex_group[i] != m.vertex_group[j]) continue;
      const double before = (m.vertices[i] - m.vertices[j]).norm(),
                   after = (blocks.vertices[i] - blocks.vertices[j]).norm();
      worst_rigid = std::max(worst_rigid, std::abs(after - before));
    }
  }
  CHECK(worst_rigid < 1e-9);
  const double rms_m = std::sqrt(sum2 / double(m.vertices.size()));
  CHECK(rms_m > 0.15);  // about sqrt(3) x 0.3 m of offset plus the turn
  CHECK(rms_m < 1.2);
  // Not a pure shift: the vertices of one building do not all move by one offset.
  double spread = 0;
  for (std::size_t i = 1; i < m.vertices.size(); ++i) {
    if (m.vertex_group[i] != m.vertex_group[0]) continue;
    spread = std::max(spread,
                      ((blocks.vertices[i] - m.vertices[i]) - (blocks.vertices[0] - m.vertices[0])).norm());
  }
  CHECK(spread > 0.01);
  checkAllGroupsClosed(blocks);
}

// RMS distance left after the best rigid motion of `from` onto `to` (Umeyama, no scale).
double rigidResidualRms(const SimMesh& from, const SimMesh& to) {
  Eigen::Matrix3Xd a(3, from.vertices.size()), b(3, to.vertices.size());
  for (std::size_t i = 0; i < from.vertices.size(); ++i) {
    a.col(Eigen::Index(i)) = from.vertices[i];
    b.col(Eigen::Index(i)) = to.vertices[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, false);
  const Eigen::Matrix3Xd moved = (t.topLeftCorner<3, 3>() * a).colwise() + t.topRightCorner<3, 1>();
  return std::sqrt((moved - b).colwise().squaredNorm().mean());
}

TEST_CASE("perturbed map: the corridor's rooms and surfaces are surveyed apart, not one rigid block") {
  const SimScene s = buildCorridorScene(1);
  const SimMesh p = perturbMesh(s.tracker_model, 0.03, 0.0, 11);
  CHECK(checkMesh(p).closed);
  CHECK(worstNonPlanarity(p) < 1e-9);
  // One block would move rigidly (residual 0): the blocks' 3 cm errors are independent, so about
  // that much is left after the best rigid fit of the whole map.
  const double residual_m = rigidResidualRms(s.tracker_model, p);
  CHECK(residual_m > 0.01);
  CHECK(residual_m < 0.08);
  // The corridor's two long walls are off independently: its width is wrong by some centimetres.
  double west = 0, east = 0;
  int n_west = 0, n_east = 0;
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const Eigen::Vector3d& v = s.tracker_model.vertices[i];
    if (v.x() < 0.5 || v.x() > 29.5 || v.z() < 0.5 || v.z() > 2.2) continue;
    if (v.y() == 1.0) west += p.vertices[i].y() - v.y(), ++n_west;
    if (v.y() == -1.0) east += p.vertices[i].y() - v.y(), ++n_east;
  }
  REQUIRE(n_west > 0);
  REQUIRE(n_east > 0);
  CHECK(std::abs(west / n_west - east / n_east) > 0.002);
}

TEST_CASE("perturbed map: the same line model as the exact map (no fold edges inside walls)") {
  for (const char* name : {"campus", "corridor"}) {
    INFO(name);
    SimScene s;
    REQUIRE(buildSceneByName(name, 1, &s));
    const SceneData exact = lineModelOf(s.tracker_model);
    const double sigma = s.map_sigma_m;  // as mapfix-sim does it: block sigma, plane sigma half of it
    const SimMesh perturbed = perturbMesh(s.tracker_model, sigma, sigma / 2, 7);
    CHECK(worstNonPlanarity(perturbed) < 1e-9);
    const SceneData noisy = lineModelOf(perturbed);
    CHECK(noisy.faces.size() == exact.faces.size());
    CHECK(noisy.edges.size() == exact.edges.size());
    CHECK(exact.edges.size() > 20);
  }
}

TEST_CASE("OBJ writer: vertices, groups and polygon faces that read back") {
  SimMesh m;
  m.beginGroup("box one");
  m.addBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3.25), 0);
  m.beginGroup("b2");
  m.addPrism({Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0), Eigen::Vector2d(4, 1), Eigen::Vector2d(1, 1),
              Eigen::Vector2d(1, 3), Eigen::Vector2d(0, 3)},
             0.5, 10.0 / 3.0, 0, 0);
  const std::string text = formatObj(m, "made by a test\nsecond line");
  std::stringstream in(text);
  std::string line;
  std::vector<Eigen::Vector3d> v;
  int faces = 0, groups = 0, comments = 0, hexagon = 0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ls >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    } else if (tag == "f") {
      ++faces;
      int count = 0, idx = 0;
      while (ls >> idx) {
        CHECK(idx >= 1);
        CHECK(idx <= int(m.vertices.size()));
        ++count;
      }
      hexagon += count == 6;
    } else if (tag == "g") {
      ++groups;
    } else if (tag == "#") {
      ++comments;
    }
  }
  CHECK(comments == 2);
  CHECK(groups == 2);
  CHECK(faces == 6 + 8);
  CHECK(hexagon == 2);  // the L-shaped prism's roof and floor stay single polygons
  REQUIRE(v.size() == m.vertices.size());
  for (std::size_t i = 0; i < v.size(); ++i) CHECK((v[i] - m.vertices[i]).norm() < 1e-8);
  CHECK(text.find("g box_one\n") != std::string::npos);
}

}  // namespace
}  // namespace mapfix::io

namespace mapfix::io {
TEST_CASE("model files as a scene: placed, merged, lit from the sky whatever the up axis") {
  const std::string path = "/tmp/mapfix_test_model_scene.obj";
  SimMesh box;
  box.addBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3), 0);
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    REQUIRE(f != nullptr);
    const std::string text = formatObj(box, "box");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift(0, 3) = 10;
  SimScene z_up, y_up;
  std::string error;
  REQUIRE_MESSAGE(modelSimScene({ModelFile{path}, ModelFile{path, shift}}, UpAxis::kPosZ, &z_up, &error), error);
  REQUIRE_MESSAGE(modelSimScene({ModelFile{path}}, UpAxis::kPosY, &y_up, &error), error);
  std::remove(path.c_str());
  CHECK(z_up.tracker_model.triangles.size() == 24);  // two boxes of 12 triangles
  CHECK(z_up.rendered.triangles.size() == 24);
  double max_x = 0;
  for (const Eigen::Vector3d& v : z_up.tracker_model.vertices) max_x = std::max(max_x, v.x());
  CHECK(max_x == doctest::Approx(11.0));
  // The sun is as high above the horizon for a +y model as for a +z one.
  const double elevation_z = z_up.lighting.to_light_model.normalized().z();
  CHECK(elevation_z > 0.5);
  CHECK(y_up.lighting.to_light_model.normalized().y() == doctest::Approx(elevation_z));
  SimScene missing;
  CHECK_FALSE(modelSimScene({ModelFile{"/nonexistent.obj"}}, UpAxis::kPosZ, &missing, &error));
  CHECK(error.find("nonexistent") != std::string::npos);
}
}  // namespace mapfix::io
