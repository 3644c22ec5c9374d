// The indoor corridor: z-up, metres; the corridor runs along +x from x = 0 to 30, centred on y = 0.
// The model is the inside surface of a union of air boxes (corridor, door reveals, rooms) built on
// one grid of all box bounds, so neighbouring faces share vertices and the surface is closed.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <Eigen/Geometry>

#include "mapfix/io/sim_scene.hpp"
#include "mapfix/sim/random.hpp"

namespace mapfix::io {
namespace {

constexpr double kLength = 30, kHalfWidth = 1.0, kWall = 0.15, kRoomDepth = 4.0, kHeight = 2.7;
constexpr double kDoorHalf = 0.45, kDoorHeight = 2.1;

struct AirBox {
  Eigen::Vector3d lo, hi;
};

struct Door {
  double x;   // centre along the corridor
  double side;  // +1: room at +y, -1: room at -y
};

std::vector<Door> doors() {
  std::vector<Door> d;
  for (int i = 0; i < 5; ++i) d.push_back({6.0 * i + 3.0, +1});
  for (int i = 0; i < 4; ++i) d.push_back({6.0 * i + 6.0, -1});
  return d;
}

std::vector<AirBox> airBoxes() {
  std::vector<AirBox> boxes = {{{0, -kHalfWidth, 0}, {kLength, kHalfWidth, kHeight}}};
  for (const Door& d : doors()) {
    const double y0 = kHalfWidth, y1 = kHalfWidth + kWall, y2 = y1 + kRoomDepth;
    const double room_x0 = d.x - 2.85, room_x1 = d.x + 2.85;
    if (d.side > 0) {
      boxes.push_back({{d.x - kDoorHalf, y0, 0}, {d.x + kDoorHalf, y1, kDoorHeight}});
      boxes.push_back({{room_x0, y1, 0}, {room_x1, y2, kHeight}});
    } else {
      boxes.push_back({{d.x - kDoorHalf, -y1, 0}, {d.x + kDoorHalf, -y0, kDoorHeight}});
      boxes.push_back({{room_x0, -y2, 0}, {room_x1, -y1, kHeight}});
    }
  }
  return boxes;
}

class CellGrid {
 public:
  explicit CellGrid(const std::vector<AirBox>& boxes) : boxes_(boxes) {
    for (const AirBox& b : boxes) {
      for (int a = 0; a < 3; ++a) {
        split_[a].push_back(b.lo[a]);
        split_[a].push_back(b.hi[a]);
      }
    }
    for (auto& s : split_) {
      std::sort(s.begin(), s.end());
      s.erase(std::unique(s.begin(), s.end()), s.end());
    }
  }

  // Faces between air and solid cells, counter-clockwise seen from the air (normal into the air).
  // Each face goes to the survey block of the air box it bounds: blockOf(box, axis, dir).
  template <class BlockOf>
  void emit(SimMesh* mesh, std::uint16_t floor, std::uint16_t ceiling, std::uint16_t wall,
            const BlockOf& blockOf) {
    int c[3];
    for (c[0] = 0; c[0] + 1 < int(split_[0].size()); ++c[0])
      for (c[1] = 0; c[1] + 1 < int(split_[1].size()); ++c[1])
        for (c[2] = 0; c[2] + 1 < int(split_[2].size()); ++c[2]) {
          const int box = boxOf(c);
          if (box < 0) continue;
          for (int a = 0; a < 3; ++a) {
            for (int dir = -1; dir <= 1; dir += 2) {
              int n[3] = {c[0], c[1], c[2]};
              n[a] += dir;
              if (boxOf(n) >= 0) continue;
              const std::uint16_t m = a != 2 ? wall : (dir < 0 ? floor : ceiling);
              emitFace(mesh, c, a, dir, m);
              mesh->polygon_group.back() = blockOf(box, a, dir);
            }
          }
        }
  }

 private:
  // The first air box that holds cell c, -1 for a solid cell.
  int boxOf(const int* c) const {
    for (int a = 0; a < 3; ++a) {
      if (c[a] < 0 || c[a] + 1 >= int(split_[a].size())) return -1;
    }
    const Eigen::Vector3d centre((split_[0][c[0]] + split_[0][c[0] + 1]) / 2,
                                 (split_[1][c[1]] + split_[1][c[1] + 1]) / 2,
                                 (split_[2][c[2]] + split_[2][c[2] + 1]) / 2);
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      const AirBox& b = boxes_[i];
      if ((centre.array() > b.lo.array()).all() && (centre.array() < b.hi.array()).all()) return int(i);
    }
    return -1;
  }

  std::uint32_t vertex(SimMesh* mesh, int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    const auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const std::uint32_t id = mesh->addVertex(Eigen::Vector3d(split_[0][i], split_[1][j], split_[2][k]));
    ids_.emplace(key, id);
    return id;
  }

  // The face of cell c on side `dir` of axis a. Corners (b0,c0) (b1,c0) (b1,c1) (b0,c1) run
  // counter-clockwise about +a (b, c cyclic after a); the air is on the -dir side.
  void emitFace(SimMesh* mesh, const int* c, int a, int dir, std::uint16_t material) {
    const int b = (a + 1) % 3, d = (a + 2) % 3;
    std::uint32_t loop[4];
    const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int q = 0; q < 4; ++q) {
      int g[3];
      g[a] = c[a] + (dir > 0 ? 1 : 0);
      g[b] = c[b] + corner[q][0];
      g[d] = c[d] + corner[q][1];
      loop[q] = vertex(mesh, g[0], g[1], g[2]);
    }
    if (dir > 0) {
      (void)mesh->addPolygon({loop[3], loop[2], loop[1], loop[0]}, material);
    } else {
      (void)mesh->addPolygon({loop[0], loop[1], loop[2], loop[3]}, material);
    }
  }

  std::vector<AirBox> boxes_;
  std::vector<double> split_[3];
  std::map<std::tuple<int, int, int>, std::uint32_t> ids_;
};

Eigen::Matrix3d yawAxes(double yaw) {
  Eigen::Matrix3d r;
  r << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  return r;
}

// Door leaf hinged at the jamb at x - 0.45, swung into the room by `open_rad` (0 = closed).
void addDoorLeaf(SimMesh* m, const Door& d, double open_rad, std::uint16_t material) {
  const double y_room = d.side * (kHalfWidth + kWall);
  const Eigen::Vector3d hinge(d.x - kDoorHalf, y_room, 0);
  const double yaw = d.side * open_rad;
  const Eigen::Matrix3d axes = yawAxes(yaw);
  const Eigen::Vector3d half(kDoorHalf - 0.01, 0.02, kDoorHeight / 2 - 0.01);
  const Eigen::Vector3d centre = hinge + axes * Eigen::Vector3d(kDoorHalf, d.side * 0.03, kDoorHeight / 2);
  m->addOrientedBox(centre, axes, half, material);
}

void addTable(SimMesh* m, const Eigen::Vector3d& at, double yaw, std::uint16_t material) {
  const Eigen::Matrix3d axes = yawAxes(yaw);
  m->addOrientedBox(at + Eigen::Vector3d(0, 0, 0.72), axes, Eigen::Vector3d(0.8, 0.4, 0.02), material);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d leg((i & 1) ? 0.72 : -0.72, (i & 2) ? 0.32 : -0.32, 0.35);
    m->addOrientedBox(at + axes * leg, axes, Eigen::Vector3d(0.03, 0.03, 0.35), material);
  }
}

void addRoomFurniture(SimScene* s, const std::vector<Door>& ds, std::uint64_t seed) {
  SimMesh& m = s->rendered;
  const std::uint16_t wood = s->addMaterial(140, TextureKind::kStripes, 0.05, 12);
  const std::uint16_t cabinet = s->addMaterial(95);
  const std::uint16_t leaf = s->addMaterial(120, TextureKind::kNoise, 0.2, 10);
  SimRandom random(seed);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const Door& d = ds[i];
    m.beginGroup("room_" + std::to_string(i) + "_furniture");
    const double open = (i % 3 == 2) ? 0.0 : 0.6 + 0.9 * random.uniform01();  // every third door shut
    addDoorLeaf(&m, d, open, leaf);
    const double y_mid = d.side * (kHalfWidth + kWall + kRoomDepth / 2);
    addTable(&m, Eigen::Vector3d(d.x + 0.8 * (random.uniform01() - 0.5), y_mid, 0),
             0.3 * (random.uniform01() - 0.5), wood);
    const double y_back = d.side * (kHalfWidth + kWall + kRoomDepth - 0.25);
    m.addBox(Eigen::Vector3d(d.x + 1.0, y_back - 0.22, 0), Eigen::Vector3d(d.x + 2.2, y_back + 0.22, 1.9),
             cabinet);
  }
}

void addCorridorClutter(SimScene* s, std::uint64_t seed) {
  SimMesh& m = s->rendered;
  const std::uint16_t lamp = s->addMaterial(255), frame = s->addMaterial(60, TextureKind::kNoise, 0.1, 60);
  const std::uint16_t bench = s->addMaterial(80);
  SimRandom random(seed ^ 0x5151);
  m.beginGroup("corridor_lights");
  for (double x = 2.0; x < kLength - 1; x += 4.0) {
    m.addBox(Eigen::Vector3d(x - 0.6, -0.15, kHeight - 0.02), Eigen::Vector3d(x + 0.6, 0.15, kHeight - 0.005),
             lamp);
  }
  m.beginGroup("corridor_pictures");
  for (double x = 4.5; x < kLength - 2; x += 6.0) {
    const double z = 1.3 + 0.3 * random.uniform01();
    m.addBox(Eigen::Vector3d(x - 0.4, kHalfWidth - 0.02, z),
             Eigen::Vector3d(x + 0.4, kHalfWidth - 0.003, z + 0.6), frame);
    m.addBox(Eigen::Vector3d(x + 1.1, -kHalfWidth + 0.003, z),
             Eigen::Vector3d(x + 1.7, -kHalfWidth + 0.02, z + 0.8), frame);
  }
  m.beginGroup("corridor_benches");
  m.addBox(Eigen::Vector3d(13.5, -kHalfWidth + 0.02, 0), Eigen::Vector3d(15.0, -kHalfWidth + 0.42, 0.45),
           bench);
  m.addBox(Eigen::Vector3d(20.6, kHalfWidth - 0.35, 0), Eigen::Vector3d(21.4, kHalfWidth - 0.02, 1.0), bench);
}

}  // namespace

SimScene buildCorridorScene(std::uint64_t seed) {
  SimScene s = emptySimScene("corridor", 0.03, Eigen::Vector3d(0.25, 0.35, 1.0), 0.55, 0.45, 20);
  const std::uint16_t floor = s.addMaterial(165, TextureKind::kTiles, 0.6, 40);
  const std::uint16_t ceiling = s.addMaterial(235, TextureKind::kNone);
  const std::uint16_t wall = s.addMaterial(205, TextureKind::kNoise, 0.3, 10);
  // Survey blocks: each corridor surface on its own (a wall, the floor, the ceiling are measured
  // separately), each room with its door reveal as one (measured from inside the room).
  const char* corridor_faces[3][2] = {{"corridor_end_south", "corridor_end_north"},
                                      {"corridor_wall_east", "corridor_wall_west"},
                                      {"corridor_floor", "corridor_ceiling"}};
  for (const auto& pair : corridor_faces) {
    for (const char* name : pair) s.tracker_model.beginGroup(name);
  }
  const std::uint32_t first_room = std::uint32_t(s.tracker_model.group_names.size());
  for (std::size_t i = 0; i < doors().size(); ++i) s.tracker_model.beginGroup("room_" + std::to_string(i));
  CellGrid(airBoxes()).emit(&s.tracker_model, floor, ceiling, wall, [&](int box, int axis, int dir) {
    return box == 0 ? std::uint32_t(2 * axis + (dir > 0 ? 1 : 0)) : first_room + std::uint32_t(box - 1) / 2;
  });
  s.tracker_model.groupVerticesByPolygons();
  s.rendered = s.tracker_model;
  addRoomFurniture(&s, doors(), seed);
  addCorridorClutter(&s, seed);
  return s;
}

}  // namespace mapfix::io
