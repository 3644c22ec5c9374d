#include "mapfix/io/sim_scene.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "mapfix/io/scene_data.hpp"

namespace mapfix::io {

MeshView SimMesh::view() const {
  return MeshView{Span<const Eigen::Vector3d>(vertices), Span<const Triangle>(triangles)};
}

std::uint32_t SimMesh::beginGroup(const std::string& name) {
  group_names.push_back(name);
  return std::uint32_t(group_names.size() - 1);
}

std::uint32_t SimMesh::addVertex(const Eigen::Vector3d& p_model) {
  if (group_names.empty()) beginGroup("default");
  vertices.push_back(p_model);
  vertex_group.push_back(std::uint32_t(group_names.size() - 1));
  return std::uint32_t(vertices.size() - 1);
}

bool SimMesh::addPolygon(const std::vector<std::uint32_t>& loop, std::uint16_t material) {
  const Eigen::Vector3d n = loop.size() >= 3 ? loopAreaVector(vertices, loop) : Eigen::Vector3d::Zero();
  if (!(n.norm() > 1e-12)) return false;
  // The model loader's ear clipping, so the simulator's triangles are the ones a loaded copy of
  // this model gets.
  std::vector<std::uint32_t> tri;
  triangulatePolygon(vertices, loop, n.normalized(), &tri);
  const std::uint32_t face = std::uint32_t(polygons.size());
  for (std::size_t t = 0; t + 2 < tri.size(); t += 3) {
    triangles.push_back(Triangle{{tri[t], tri[t + 1], tri[t + 2]}, face});
    triangle_material.push_back(material);
  }
  polygons.push_back(loop);
  polygon_group.push_back(group_names.empty() ? 0 : std::uint32_t(group_names.size() - 1));
  return true;
}

void SimMesh::addOrientedBox(const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
                             const Eigen::Vector3d& half, std::uint16_t material) {
  std::uint32_t c[8];
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    c[i] = addVertex(centre + axes * s.cwiseProduct(half));
  }
  // Corner i has bit 0 = +x, bit 1 = +y, bit 2 = +z; each loop is counter-clockwise from outside
  // for a right-handed `axes`.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) (void)addPolygon({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, material);
}

void SimMesh::addBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint16_t material) {
  addOrientedBox((lo + hi) / 2, Eigen::Matrix3d::Identity(), (hi - lo) / 2, material);
}

void SimMesh::addPrism(const std::vector<Eigen::Vector2d>& footprint, double z0, double z1,
                       std::uint16_t wall, std::uint16_t roof) {
  const std::size_t n = footprint.size();
  std::vector<std::uint32_t> bottom(n), top(n);
  for (std::size_t i = 0; i < n; ++i) {
    bottom[i] = addVertex(Eigen::Vector3d(footprint[i].x(), footprint[i].y(), z0));
    top[i] = addVertex(Eigen::Vector3d(footprint[i].x(), footprint[i].y(), z1));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    (void)addPolygon({bottom[i], bottom[j], top[j], top[i]}, wall);
  }
  (void)addPolygon(top, roof);
  (void)addPolygon(std::vector<std::uint32_t>(bottom.rbegin(), bottom.rend()), roof);
}

void SimMesh::groupVerticesByPolygons() {
  std::vector<bool> seen(vertices.size(), false);
  for (std::size_t p = 0; p < polygons.size(); ++p) {
    for (std::uint32_t v : polygons[p]) {
      if (!seen[v]) vertex_group[v] = polygon_group[p];
      seen[v] = true;
    }
  }
}

void SimMesh::append(const SimMesh& other) {
  const std::uint32_t v0 = std::uint32_t(vertices.size()), p0 = std::uint32_t(polygons.size());
  const std::uint32_t g0 = std::uint32_t(group_names.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (std::uint32_t g : other.vertex_group) vertex_group.push_back(g + g0);
  group_names.insert(group_names.end(), other.group_names.begin(), other.group_names.end());
  for (Triangle t : other.triangles) {
    for (std::uint32_t& v : t.v) v += v0;
    t.face += p0;
    triangles.push_back(t);
  }
  triangle_material.insert(triangle_material.end(), other.triangle_material.begin(),
                           other.triangle_material.end());
  for (std::vector<std::uint32_t> loop : other.polygons) {
    for (std::uint32_t& v : loop) v += v0;
    polygons.push_back(loop);
  }
  for (std::uint32_t g : other.polygon_group) polygon_group.push_back(g + g0);
}

MaterialView SimScene::materialView() const {
  return MaterialView{Span<const std::uint16_t>(rendered.triangle_material), Span<const Material>(materials)};
}

std::uint16_t SimScene::addMaterial(std::uint8_t albedo, TextureKind texture, double scale_m,
                                    std::uint8_t contrast) {
  Material m;
  m.albedo = albedo;
  m.texture = texture;
  m.scale_m = scale_m;
  m.contrast = contrast;
  m.seed = std::uint32_t(0x9E3779B9u * (materials.size() + 1));
  materials.push_back(m);
  return std::uint16_t(materials.size() - 1);
}

SimScene emptySimScene(const std::string& name, double map_sigma_m, const Eigen::Vector3d& to_light_model,
                       double ambient, double diffuse, std::uint8_t sky) {
  SimScene s;
  s.name = name;
  s.up = UpAxis::kPosZ;
  s.map_sigma_m = map_sigma_m;
  s.lighting = Lighting{to_light_model, ambient, diffuse, sky};
  return s;
}

bool buildSceneByName(const std::string& name, std::uint64_t seed, SimScene* scene) {
  if (name == "campus") {
    *scene = buildCampusScene(seed);
  } else if (name == "corridor") {
    *scene = buildCorridorScene(seed);
  } else {
    return false;
  }
  return true;
}

namespace {

MeshCheck checkTriangles(const SimMesh& mesh, const std::vector<std::uint32_t>& triangle_ids,
                         const std::vector<std::uint32_t>& pos) {
  MeshCheck c;
  c.finite = true;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::uint32_t ti : triangle_ids) {
    const Triangle& t = mesh.triangles[ti];
    const Eigen::Vector3d& a = mesh.vertices[t.v[0]];
    c.finite =
        c.finite && a.allFinite() && mesh.vertices[t.v[1]].allFinite() && mesh.vertices[t.v[2]].allFinite();
    if (!((mesh.vertices[t.v[1]] - a).cross(mesh.vertices[t.v[2]] - a).norm() > 1e-12))
      ++c.degenerate_triangles;
    for (int k = 0; k < 3; ++k) ++directed[{pos[t.v[k]], pos[t.v[(k + 1) % 3]]}];
  }
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    const int reverse = back == directed.end() ? 0 : back->second;
    if (count > 1 || reverse > 1)
      ++c.nonmanifold_edges;
    else if (reverse == 0)
      ++c.boundary_edges;
  }
  c.closed = c.finite && c.boundary_edges == 0 && c.nonmanifold_edges == 0 && c.degenerate_triangles == 0 &&
             !triangle_ids.empty();
  return c;
}

}  // namespace

MeshCheck checkMesh(const SimMesh& mesh) {
  std::vector<std::uint32_t> all(mesh.triangles.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
  return checkTriangles(mesh, all, weldVertices(mesh.vertices));
}

std::vector<MeshCheck> checkMeshPerGroup(const SimMesh& mesh) {
  std::vector<std::vector<std::uint32_t>> per_group(mesh.group_names.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    per_group[mesh.polygon_group[mesh.triangles[i].face]].push_back(std::uint32_t(i));
  }
  const std::vector<std::uint32_t> pos = weldVertices(mesh.vertices);
  std::vector<MeshCheck> out;
  for (const auto& ids : per_group) out.push_back(checkTriangles(mesh, ids, pos));
  return out;
}

}  // namespace mapfix::io
