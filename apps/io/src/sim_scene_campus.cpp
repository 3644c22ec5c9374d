// The outdoor campus: z-up, metres, origin at the campus centre on the ground.
#include <cmath>

#include <Eigen/Geometry>

#include "mapfix/io/sim_scene.hpp"
#include "mapfix/sim/random.hpp"

namespace mapfix::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Building {
  const char* name;
  std::vector<Eigen::Vector2d> footprint;  // counter-clockwise from above
  double height_m;
};

std::vector<Eigen::Vector2d> shifted(std::vector<Eigen::Vector2d> p, double dx, double dy) {
  for (Eigen::Vector2d& q : p) q += Eigen::Vector2d(dx, dy);
  return p;
}

std::vector<Building> campusBuildings() {
  using V = Eigen::Vector2d;
  return {
      {"library_L", shifted({V(0, 0), V(30, 0), V(30, 12), V(12, 12), V(12, 26), V(0, 26)}, -42, -34), 18.0},
      {"tower", shifted({V(0, 0), V(14, 0), V(14, 14), V(0, 14)}, -4, -6), 45.0},
      {"hall_T",
       shifted({V(0, 0), V(12, 0), V(12, 14), V(22, 14), V(22, 24), V(-10, 24), V(-10, 14), V(0, 14)}, 22,
               -36),
       24.0},
      {"lab_U",
       shifted({V(0, 0), V(34, 0), V(34, 20), V(24, 20), V(24, 9), V(10, 9), V(10, 20), V(0, 20)}, -40, 14),
       12.0},
      {"office_L", shifted({V(0, 0), V(10, 0), V(10, 22), V(26, 22), V(26, 32), V(0, 32)}, 18, 2), 30.0},
      {"annex", shifted({V(0, 0), V(9, 0), V(9, 8), V(0, 8)}, -2, -22), 12.0},
  };
}

// Windows: dark panes standing 8 cm proud of each facade, one per 3.5 m floor and bay.
void addWindows(SimMesh* mesh, const Building& b, std::uint16_t glass) {
  const std::size_t n = b.footprint.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = b.footprint[i], c = b.footprint[(i + 1) % n];
    const double len = (c - a).norm();
    const Eigen::Vector2d along = (c - a) / len;
    const Eigen::Vector3d x(along.x(), along.y(), 0), out(along.y(), -along.x(), 0);  // outward for CCW
    Eigen::Matrix3d axes;
    axes << x, Eigen::Vector3d::UnitZ(), x.cross(Eigen::Vector3d::UnitZ());
    const int bays = int(std::floor((len - 1.5) / 3.5));
    for (int bay = 0; bay < bays; ++bay) {
      const double s = (len - bays * 3.5) / 2 + 3.5 * (bay + 0.5);
      for (double z = 1.2; z + 1.8 < b.height_m - 0.8; z += 3.5) {
        const Eigen::Vector3d centre =
            Eigen::Vector3d(a.x(), a.y(), 0) + x * s + out * 0.08 + Eigen::Vector3d(0, 0, z + 0.9);
        mesh->addOrientedBox(centre, axes, Eigen::Vector3d(0.7, 0.9, 0.06), glass);
      }
    }
  }
}

bool insideAny(const std::vector<Building>& buildings, const Eigen::Vector2d& p, double margin) {
  for (const Building& b : buildings) {
    Eigen::Vector2d lo = b.footprint[0], hi = b.footprint[0];
    for (const Eigen::Vector2d& q : b.footprint) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    if ((p.array() > lo.array() - margin).all() && (p.array() < hi.array() + margin).all()) return true;
  }
  return false;
}

// A tree: square trunk and a double hexagonal pyramid crown (closed, 12 triangles).
void addTree(SimMesh* mesh, const Eigen::Vector2d& at, double height, std::uint16_t trunk,
             std::uint16_t crown) {
  mesh->addBox(Eigen::Vector3d(at.x() - 0.2, at.y() - 0.2, 0),
               Eigen::Vector3d(at.x() + 0.2, at.y() + 0.2, height * 0.45), trunk);
  const double r = height * 0.3, zm = height * 0.55;
  const std::uint32_t top = mesh->addVertex(Eigen::Vector3d(at.x(), at.y(), height));
  const std::uint32_t bottom = mesh->addVertex(Eigen::Vector3d(at.x(), at.y(), height * 0.3));
  std::uint32_t ring[6];
  for (int i = 0; i < 6; ++i) {
    const double a = kPi / 3 * i;
    ring[i] = mesh->addVertex(Eigen::Vector3d(at.x() + r * std::cos(a), at.y() + r * std::sin(a), zm));
  }
  for (int i = 0; i < 6; ++i) {
    (void)mesh->addPolygon({ring[i], ring[(i + 1) % 6], top}, crown);
    (void)mesh->addPolygon({ring[(i + 1) % 6], ring[i], bottom}, crown);
  }
}

void addClutter(SimScene* s, const std::vector<Building>& buildings, std::uint64_t seed) {
  SimMesh& m = s->rendered;
  const std::uint16_t glass = s->addMaterial(45, TextureKind::kNoise, 0.4, 12);
  for (const Building& b : buildings) {
    m.beginGroup(std::string(b.name) + "_windows");
    addWindows(&m, b, glass);
  }
  const std::uint16_t trunk = s->addMaterial(70), crown = s->addMaterial(95, TextureKind::kNoise, 0.5, 50);
  const std::uint16_t car = s->addMaterial(160, TextureKind::kNone);
  SimRandom random(seed);
  int trees = 0, cars = 0;
  for (int attempt = 0; attempt < 400 && (trees < 28 || cars < 10); ++attempt) {
    const Eigen::Vector2d p(random.uniform01() * 130 - 65, random.uniform01() * 130 - 65);
    if (insideAny(buildings, p, 4.0)) continue;
    if (trees < 28) {
      m.beginGroup("tree_" + std::to_string(trees++));
      addTree(&m, p, 6.0 + 6.0 * random.uniform01(), trunk, crown);
    } else {
      m.beginGroup("car_" + std::to_string(cars++));
      const double yaw = random.uniform01() * kPi;
      Eigen::Matrix3d axes;
      axes << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
      m.addOrientedBox(Eigen::Vector3d(p.x(), p.y(), 0.75), axes, Eigen::Vector3d(2.2, 0.9, 0.75), car);
    }
  }
  m.beginGroup("ground");
  const std::uint16_t ground = s->addMaterial(125, TextureKind::kNoise, 3.0, 40);
  m.addBox(Eigen::Vector3d(-200, -200, -1), Eigen::Vector3d(200, 200, 0), ground);
}

}  // namespace

SimScene buildCampusScene(std::uint64_t seed) {
  // Map error: the issue-6 outdoor target, a map off by sigma 0.2 m.
  SimScene s = emptySimScene("campus", 0.2, Eigen::Vector3d(0.45, -0.35, 0.82), 0.42, 0.58, 225);
  const std::vector<Building> buildings = campusBuildings();
  const std::uint8_t facade_albedo[] = {200, 170, 215, 185, 160, 205};
  const std::uint16_t roof = s.addMaterial(105, TextureKind::kNoise, 1.0, 25);
  for (std::size_t i = 0; i < buildings.size(); ++i) {
    const std::uint16_t wall = s.addMaterial(facade_albedo[i % 6], TextureKind::kNoise, 0.6, 14);
    s.tracker_model.beginGroup(buildings[i].name);
    s.tracker_model.addPrism(buildings[i].footprint, 0.0, buildings[i].height_m, wall, roof);
  }
  s.rendered = s.tracker_model;
  addClutter(&s, buildings, seed);
  return s;
}

}  // namespace mapfix::io
