// The map as a survey would have it (perturbMesh in sim_scene.hpp). Real maps are wrong in two
// ways that both keep walls flat: a whole building (or wall block) is off by a rigid shift and
// a small turn, and each surveyed plane is off by its own offset and tilt. Vertices then sit
// where their planes meet, so no face folds and the line model keeps exactly its edges.
#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/sim/random.hpp"

namespace mapfix::io {
namespace {

Eigen::Vector3d gaussian3(SimRandom* random, double sigma) {
  const double x = random->gaussian(), y = random->gaussian(), z = random->gaussian();
  return Eigen::Vector3d(x, y, z) * sigma;
}

// Centroid and radius of a set of points (at least 1 m, so small blocks and
// planes do not get large turns).
struct Extent {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_m = 1.0;
};

Extent extentOf(const std::vector<Eigen::Vector3d>& points) {
  Extent e;
  if (points.empty()) return e;
  for (const Eigen::Vector3d& p : points) e.centre += p;
  e.centre /= double(points.size());
  for (const Eigen::Vector3d& p : points) e.radius_m = std::max(e.radius_m, (p - e.centre).norm());
  return e;
}

// The vertices of each block: those of its polygons, each once (a vertex where a room meets the
// corridor's floor belongs to both).
std::vector<std::vector<Eigen::Vector3d>> blockPoints(const SimMesh& model) {
  std::vector<std::vector<std::uint32_t>> ids(model.group_names.size());
  for (std::size_t p = 0; p < model.polygons.size(); ++p)
    ids[model.polygon_group[p]].insert(ids[model.polygon_group[p]].end(), model.polygons[p].begin(),
                                       model.polygons[p].end());
  std::vector<std::vector<Eigen::Vector3d>> points(ids.size());
  for (std::size_t g = 0; g < ids.size(); ++g) {
    std::sort(ids[g].begin(), ids[g].end());
    ids[g].erase(std::unique(ids[g].begin(), ids[g].end()), ids[g].end());
    for (std::uint32_t v : ids[g]) points[g].push_back(model.vertices[v]);
  }
  return points;
}

// Each block moved by a Gaussian offset of block_sigma and turned about its centroid by a
// rotation vector of block_sigma / (2 radius) per axis (a building 20 m across turns by about
// 0.4 degrees for a 25 cm map error: its far corners move by about the offset).
std::vector<Pose> blockErrors(const SimMesh& model, double block_sigma_m, SimRandom* random) {
  std::vector<Pose> out;
  for (const auto& p : blockPoints(model)) {
    const Extent e = extentOf(p);
    const Eigen::Vector3d offset = gaussian3(random, block_sigma_m);
    const Eigen::Matrix3d turn = expSO3(gaussian3(random, block_sigma_m / (2 * e.radius_m)));
    out.push_back(Pose(turn, e.centre + offset - turn * e.centre));
  }
  return out;
}

// A plane n . x = d, n unit with a canonical sign (the largest component positive), so both
// sides of one plane are one plane.
struct Plane {
  Eigen::Vector3d n;
  double d;
};

Plane planeOf(const std::vector<Eigen::Vector3d>& v, const std::vector<std::uint32_t>& loop) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < loop.size(); ++i) {
    n += v[loop[i]].cross(v[loop[(i + 1) % loop.size()]]);
    c += v[loop[i]];
  }
  n.normalize();
  Eigen::Index k = 0;
  n.cwiseAbs().maxCoeff(&k);
  if (n[k] < 0) n = -n;
  return Plane{n, n.dot(c / double(loop.size()))};
}

// The surveyed planes: connected coplanar polygons are one plane (a wall split into cells stays
// one wall; the floor that runs from the corridor through the doors into the rooms is one
// floor); coplanar polygons that do not touch are surveyed apart (the two wings' facades of a
// T-shaped building). A plane belongs to the block that has most of its area.
struct PlaneSet {
  std::vector<Plane> planes;
  std::vector<std::uint32_t> plane_block;
  std::vector<std::uint32_t> polygon_plane;
};

std::uint32_t findRoot(std::vector<std::uint32_t>* parent, std::uint32_t i) {
  while ((*parent)[i] != i) i = (*parent)[i] = (*parent)[(*parent)[i]];
  return i;
}

// Union of the polygons that share an edge and lie on one plane (to 1 um, 1e-6).
std::vector<std::uint32_t> coplanarRoots(const SimMesh& model, const std::vector<std::uint32_t>& weld,
                                         const std::vector<Plane>& plane) {
  using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t, std::int64_t>;
  auto q = [](double x) { return static_cast<std::int64_t>(std::llround(x * 1e6)); };
  auto key = [&](std::uint32_t p) {
    return Key(q(plane[p].n.x()), q(plane[p].n.y()), q(plane[p].n.z()), q(plane[p].d));
  };
  std::vector<std::uint32_t> parent(model.polygons.size());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge_polygons;
  for (std::uint32_t p = 0; p < model.polygons.size(); ++p) {
    const auto& loop = model.polygons[p];
    parent[p] = p;
    for (std::size_t k = 0; k < loop.size(); ++k)
      edge_polygons[std::minmax(weld[loop[k]], weld[loop[(k + 1) % loop.size()]])].push_back(p);
  }
  for (const auto& [edge, polygons] : edge_polygons) {
    for (std::size_t i = 1; i < polygons.size(); ++i) {
      if (key(polygons[i]) == key(polygons[0]))
        parent[findRoot(&parent, polygons[i])] = findRoot(&parent, polygons[0]);
    }
  }
  for (std::uint32_t p = 0; p < model.polygons.size(); ++p) parent[p] = findRoot(&parent, p);
  return parent;
}

PlaneSet planesOf(const SimMesh& model, const std::vector<std::uint32_t>& weld) {
  std::vector<Plane> plane(model.polygons.size());
  for (std::uint32_t p = 0; p < model.polygons.size(); ++p)
    plane[p] = planeOf(model.vertices, model.polygons[p]);
  const std::vector<std::uint32_t> root = coplanarRoots(model, weld, plane);
  PlaneSet s;
  std::map<std::uint32_t, std::uint32_t> ids;
  std::vector<std::map<std::uint32_t, double>> block_area;
  for (std::uint32_t p = 0; p < model.polygons.size(); ++p) {
    const auto it = ids.emplace(root[p], std::uint32_t(s.planes.size())).first;
    if (it->second == s.planes.size()) {
      s.planes.push_back(plane[p]);
      block_area.emplace_back();
    }
    s.polygon_plane.push_back(it->second);
    block_area[it->second][model.polygon_group[p]] +=
        loopAreaVector(model.vertices, model.polygons[p]).norm();
  }
  for (const auto& areas : block_area) {
    const auto most = std::max_element(areas.begin(), areas.end(),
                                       [](const auto& x, const auto& y) { return x.second < y.second; });
    s.plane_block.push_back(most->first);
  }
  return s;
}

// Each plane moved with its block, then shifted along its normal by plane_sigma and tilted
// about its centroid by plane_sigma / (2 radius) about a random in-plane axis (its rim moves by
// about half the offset again).
void perturbPlanes(const SimMesh& model, const std::vector<Pose>& block, double plane_sigma_m,
                   SimRandom* random, PlaneSet* set) {
  std::vector<std::vector<Eigen::Vector3d>> points(set->planes.size());
  for (std::size_t p = 0; p < model.polygons.size(); ++p) {
    for (std::uint32_t v : model.polygons[p]) points[set->polygon_plane[p]].push_back(model.vertices[v]);
  }
  for (std::size_t i = 0; i < set->planes.size(); ++i) {
    const Pose& moved = block[set->plane_block[i]];
    const Extent e = extentOf(points[i]);
    const Eigen::Vector3d n_moved = moved.rotation * set->planes[i].n;
    Eigen::Vector3d tilt = gaussian3(random, plane_sigma_m / (2 * e.radius_m));
    tilt -= n_moved * n_moved.dot(tilt);
    const Eigen::Vector3d n = expSO3(tilt) * n_moved;
    set->planes[i] = Plane{n, n.dot(moved.apply(e.centre)) + plane_sigma_m * random->gaussian()};
  }
}

// The point nearest to p on all the planes: exact for up to three independent planes; the
// weighted least-squares compromise when more planes meet at one vertex than can, or when they
// are nearly parallel.
Eigen::Vector3d meet(const Eigen::Vector3d& p, const std::vector<const Plane*>& planes) {
  const Eigen::Index k = Eigen::Index(planes.size());
  Eigen::MatrixXd n(k, 3);
  Eigen::VectorXd r(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    n.row(i) = planes[std::size_t(i)]->n.transpose();
    r[i] = planes[std::size_t(i)]->d - planes[std::size_t(i)]->n.dot(p);
  }
  if (k <= 3) {
    const Eigen::MatrixXd gram = n * n.transpose();
    if (gram.determinant() > 1e-6) return p + n.transpose() * gram.ldlt().solve(r);
  }
  constexpr double kWeight = 1e6;
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() + kWeight * n.transpose() * n;
  return p + a.ldlt().solve(kWeight * n.transpose() * r);
}

}  // namespace

SimMesh perturbMesh(const SimMesh& model, double block_sigma_m, double plane_sigma_m, std::uint64_t seed) {
  SimRandom random(seed);
  const std::vector<Pose> block = blockErrors(model, block_sigma_m, &random);
  const std::vector<std::uint32_t> weld = weldVertices(model.vertices);
  PlaneSet set = planesOf(model, weld);
  perturbPlanes(model, block, plane_sigma_m, &random, &set);
  // The planes through each distinct position, whatever block they belong to: vertices at one
  // position move as one, so the mesh stays closed where a room meets the corridor.
  std::map<std::uint32_t, std::vector<const Plane*>> through;
  for (std::size_t p = 0; p < model.polygons.size(); ++p) {
    for (std::uint32_t v : model.polygons[p]) {
      auto& list = through[weld[v]];
      const Plane* plane = &set.planes[set.polygon_plane[p]];
      if (std::find(list.begin(), list.end(), plane) == list.end()) list.push_back(plane);
    }
  }
  SimMesh out = model;
  for (std::size_t i = 0; i < out.vertices.size(); ++i) {
    // Start from where the block of the position's first vertex puts it (a vertex on fewer than
    // three planes keeps that position along them).
    const std::uint32_t first = weld[i];
    out.vertices[i] = block[model.vertex_group[first]].apply(model.vertices[first]);
    const auto it = through.find(weld[i]);
    if (it != through.end()) out.vertices[i] = meet(out.vertices[i], it->second);
  }
  return out;
}

}  // namespace mapfix::io
