#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "mapfix/io/obj.hpp"
#include "mapfix/io/tin.hpp"
#include "mapfix_test.hpp"
#include "model_fixtures.hpp"

namespace {

using mapfix::io::LoadError;
using mapfix::io::SceneData;

bool parseObj(const std::string& text, SceneData* scene, LoadError* error, bool merge = true) {
  mapfix::io::SceneBuilder builder;
  mapfix::io::ObjOptions options;
  options.merge_coplanar = merge;
  if (!mapfix::io::parseObj(text, "test.obj", Eigen::Matrix4d::Identity(), options, &builder, error))
    return false;
  *scene = builder.finish(mapfix::io::SceneOptions());
  return true;
}

// The TIN input of an OBJ text: its vertices and triangles.
struct Tin {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

Tin tinOf(const std::string& obj) {
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(obj, &scene, &error, false));
  Tin t;
  t.vertices = scene.vertices;
  for (const mapfix::Triangle& tri : scene.triangles) t.triangles.push_back({tri.v[0], tri.v[1], tri.v[2]});
  return t;
}

double loopArea(const Tin& t, const std::vector<std::uint32_t>& loop, const Eigen::Vector3d& normal) {
  return 0.5 * mapfix::io::loopAreaVector(t.vertices, loop).dot(normal);
}

}  // namespace

TEST_CASE("obj: quads, v/vt/vn and negative references, groups, comments") {
  const std::string text =
      "# a unit square and a triangle\n"
      "mtllib x.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3//1 4\n"
      "g second  # trailing comment\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\ns off\nusemtl m\n";
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(text, &scene, &error, false));
  REQUIRE(scene.faces.size() == 2);
  CHECK(scene.face_names[0] == "first");
  CHECK(scene.face_names[1] == "second");
  CHECK(scene.face_sources[1].line == 15);
  CHECK(scene.faces[1].normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(scene.vertices[scene.loop_indices[scene.loops[1].first]].isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(scene.edges.size() == 7);
}

TEST_CASE("obj: l polylines become free segments; free-form geometry is reported") {
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3\ncstype bspline\ncurv 0 1 1 2\n", &scene, &error));
  CHECK(scene.edges.size() == 2);
  REQUIRE(scene.unsupported.size() == 2);
  CHECK(scene.unsupported[1].kind == "curv");
  CHECK(scene.unsupported[1].where.line == 6);
}

TEST_CASE("obj: bad input is an error with file and line") {
  const std::pair<std::string, int> cases[] = {
      {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", 3},            // reference out of range
      {"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 -4\n", 4},  // negative reference out of range
      {"v 0 0 0\nf 1 0 1\n", 2},                     // zero reference
      {"v 0 nan 0\n", 1},                            // NaN
      {"v 0 0\n", 1},                                // truncated vertex
      {"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", 4},   // degenerate (collinear) face
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", 3},              // too few references
      {"\n\nfrobnicate 1 2\n", 3},                   // unknown statement
      {"v 0 0 0\nf 1/x/2 1 1\n", 2},
  };
  for (bool merge : {false, true}) {
    for (const auto& c : cases) {
      SceneData scene;
      LoadError error;
      INFO(c.first);
      CHECK_FALSE(parseObj(c.first, &scene, &error, merge));
      CHECK(error.where.file == "test.obj");
      CHECK(error.where.line == c.second);
    }
  }
}

TEST_CASE("TIN: a tessellated box becomes six quadrilaterals and twelve model edges") {
  const Tin t = tinOf(mapfix::test::tessellatedBoxObj(2, 3, 4, 3));
  REQUIRE(t.triangles.size() == 6 * 18);
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 6);
  for (const mapfix::io::TinPolygon& p : r.polygons) {
    CHECK(p.triangles.size() == 18);
    REQUIRE(p.loops.size() == 1);
    CHECK(p.loops[0].size() == 4);  // the grid's collinear boundary vertices are gone
    CHECK(loopArea(t, p.loops[0], p.normal) > 0);
  }
  // Through the OBJ loader: one face per side, only the box's 12 edges in the line model.
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::tessellatedBoxObj(2, 3, 4, 3), &scene, &error));
  CHECK(scene.faces.size() == 6);
  CHECK(scene.edges.size() == 12);
  for (const mapfix::ModelEdge& e : scene.edges) CHECK(e.faceCount() == 2);
}

TEST_CASE("TIN: an L-shaped building keeps its six-cornered roof") {
  const Tin t = tinOf(mapfix::test::lShapedBuildingObj(12));
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 8);  // roof, floor, six walls
  int six = 0;
  for (const mapfix::io::TinPolygon& p : r.polygons) {
    REQUIRE(p.loops.size() == 1);
    if (p.loops[0].size() == 6) {
      ++six;
      CHECK(std::abs(loopArea(t, p.loops[0], p.normal)) == doctest::Approx(20 * 8 + 8 * 12));
    } else {
      CHECK(p.loops[0].size() == 4);
    }
  }
  CHECK(six == 2);
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::lShapedBuildingObj(12), &scene, &error));
  CHECK(scene.edges.size() == 18);  // 6 roof, 6 floor, 6 vertical corners (one concave)
  int vertical = 0;
  for (const mapfix::ModelEdge& e : scene.edges) vertical += e.direction == mapfix::EdgeDirection::kVertical;
  CHECK(vertical == 6);
}

TEST_CASE("TIN: a plate with a hole has an outline and a hole of opposite orientation") {
  const Tin t = tinOf(mapfix::test::plateWithHoleObj());
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 1);
  const mapfix::io::TinPolygon& p = r.polygons[0];
  REQUIRE(p.loops.size() == 2);
  CHECK(p.loops[0].size() == 4);
  CHECK(p.loops[1].size() == 4);
  CHECK(loopArea(t, p.loops[0], p.normal) == doctest::Approx(9));
  CHECK(loopArea(t, p.loops[1], p.normal) == doctest::Approx(-1));
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::plateWithHoleObj(), &scene, &error));
  REQUIRE(scene.faces.size() == 1);
  CHECK(scene.faces[0].loop_count == 2);
  CHECK(scene.triangles.size() == 16);
  CHECK(scene.edges.size() == 8);  // the outline's 4 and the hole's 4
  for (const mapfix::ModelEdge& e : scene.edges) {
    // The face lies on the inward side: towards the plate's material, away from the hole.
    const Eigen::Vector3d mid = 0.5 * (e.p_model[0] + e.p_model[1]) + 0.25 * e.inward[0];
    const bool in_hole = mid.x() > 1 && mid.x() < 2 && mid.y() > 1 && mid.y() < 2;
    const bool outside = mid.x() < 0 || mid.x() > 3 || mid.y() < 0 || mid.y() > 3;
    CHECK_FALSE(in_hole);
    CHECK_FALSE(outside);
  }
}

TEST_CASE("TIN: the angle tolerance decides whether a slight fold is one plane") {
  // Two triangles sharing an edge, folded by 0.5 degrees.
  const double fold = 0.5 * 3.14159265358979 / 180;
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, std::sin(fold)}};
  const std::vector<std::array<std::uint32_t, 3>> tris = {{0, 1, 2}, {1, 3, 2}};
  mapfix::io::TinOptions options;
  options.angle_tolerance_rad = 1.0 * 3.14159265358979 / 180;
  CHECK(mapfix::io::tinToPolygons(v, tris, options).polygons.size() == 1);
  options.angle_tolerance_rad = 0.1 * 3.14159265358979 / 180;
  CHECK(mapfix::io::tinToPolygons(v, tris, options).polygons.size() == 2);
  // Degenerate triangles are counted, not grouped.
  const std::vector<std::array<std::uint32_t, 3>> with_sliver = {{0, 1, 2}, {0, 1, 1}};
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(v, with_sliver, {});
  CHECK(r.polygons.size() == 1);
  CHECK(r.degenerate_triangles == 1);
}

namespace {

// A tessellated box as a survey delivers it: every vertex off by Gaussian noise (a fixed LCG and
// Box-Muller, so the text is the same everywhere), printed with 9 significant digits.
std::string noisyBoxObj(double sx, double sy, double sz, int n, double sigma_m, std::uint32_t seed) {
  std::istringstream in(mapfix::test::tessellatedBoxObj(sx, sy, sz, n));
  std::ostringstream out;
  out.precision(9);
  std::uint64_t state = seed;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (double(state >> 11) + 0.5) / 9007199254740992.0;
  };
  // One offset per distinct position, so the faces stay connected along the box edges.
  std::map<std::array<double, 3>, Eigen::Vector3d> offset;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) {
      out << line << "\n";
      continue;
    }
    std::istringstream ls(line.substr(2));
    std::array<double, 3> p{};
    ls >> p[0] >> p[1] >> p[2];
    auto it = offset.find(p);
    if (it == offset.end()) {
      Eigen::Vector3d d;
      for (int k = 0; k < 3; ++k)
        d[k] = sigma_m * std::sqrt(-2 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
      it = offset.emplace(p, d).first;
    }
    out << "v " << p[0] + it->second.x() << " " << p[1] + it->second.y() << " " << p[2] + it->second.z()
        << "\n";
  }
  return out.str();
}

// Model edges that are not on one of the box's 12 edges: folds inside a face.
int foldEdges(const SceneData& scene, double sx, double sy, double sz, double slack_m) {
  auto onBoxEdge = [&](const Eigen::Vector3d& p) {
    int on_faces = 0;
    const double size[3] = {sx, sy, sz};
    for (int k = 0; k < 3; ++k) on_faces += std::abs(p[k]) < slack_m || std::abs(p[k] - size[k]) < slack_m;
    return on_faces >= 2;
  };
  int folds = 0;
  for (const mapfix::ModelEdge& e : scene.edges)
    folds += !(onBoxEdge(e.p_model[0]) && onBoxEdge(e.p_model[1]));
  return folds;
}

}  // namespace

SceneData noisyBoxScene(const std::string& obj, double coplanar_tolerance_deg) {
  mapfix::io::SceneBuilder builder;
  LoadError error;
  REQUIRE(mapfix::io::parseObj(obj, "noisy.obj", Eigen::Matrix4d::Identity(), mapfix::io::ObjOptions{},
                               &builder, &error));
  mapfix::io::SceneOptions options;
  options.coplanar_tolerance_rad = coplanar_tolerance_deg * 3.14159265358979 / 180;
  return builder.finish(options);
}

TEST_CASE("TIN noise: a noisy tessellated box has no fold edges inside its faces at a 5 degree tolerance") {
  // A 10 x 12 x 8 m block tessellated at about 1.3 m with 1 cm of survey noise: its triangles'
  // normals scatter by about a degree, as a TIN facade's do, so the TIN regions (1 degree) split
  // each side into many faces that meet at small folds.
  for (std::uint32_t seed : {7u, 8u, 9u}) {
    INFO("seed " << seed);
    const std::string obj = noisyBoxObj(10, 12, 8, 8, 0.01, seed);
    const SceneData scene = noisyBoxScene(obj, 5.0);
    CHECK(scene.faces.size() > 6);
    CHECK(foldEdges(scene, 10, 12, 8, 0.05) == 0);
    // Every box edge is still there: at least its 12 edges, each between two sides that meet at
    // about 90 degrees.
    CHECK(scene.edges.size() >= 12);
    for (const mapfix::ModelEdge& e : scene.edges) {
      REQUIRE(e.faceCount() == 2);
      CHECK(std::abs(e.normal[0].dot(e.normal[1])) < 0.1);
    }
    // The 1-degree tolerance of exact CAD models takes the noise for folds.
    CHECK(foldEdges(noisyBoxScene(obj, 1.0), 10, 12, 8, 0.05) > 50);
  }
}
