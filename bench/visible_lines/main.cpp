// mapfix-bench-visible-lines: median time of VisibleLines::compute() (depth buffer of the faces,
// 3D clipping, hidden-line sampling) for
//   1. Castle-simu (chateau.cao + parts + placed cube.cao) at the 40 ground-truth poses, 640x480;
//   2. a generated city block grid of 100,000 triangles (400 buildings, tessellated walls and
//      roofs as TIN exports have them), seen obliquely from 60 m with the whole grid in view.
// Targets (issue 3): <= 0.5 ms and <= 5 ms. One thread; each figure at depth-buffer scales
// 0.25, 0.5 (the default) and 1.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/obj.hpp"
#include "mapfix/model/visible_lines.hpp"

namespace {

using Clock = std::chrono::steady_clock;

mapfix::Intrinsics vga(double f) {
  mapfix::Intrinsics k;
  k.fx = k.fy = f;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return k;
}

struct Result {
  double median_ms = 0;
  std::size_t segments = 0;
};

// Median over `runs` passes over all poses, per compute() call.
Result timeCompute(const mapfix::io::SceneData& scene, const std::vector<mapfix::Pose>& poses,
                   const mapfix::Intrinsics& k, mapfix::VisibleLinesConfig config, int runs) {
  std::vector<unsigned char> memory(mapfix::VisibleLines::arenaBytes(k, config));
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::VisibleLines lines;
  if (!mapfix::ok(lines.init(mapfix::Camera(k), config, &arena))) return {};
  static mapfix::FixedVector<mapfix::VisibleSegment, 65536> out;
  std::vector<double> ms;
  std::size_t segments = 0;
  const mapfix::SceneView view = scene.view();
  for (int r = 0; r < runs; ++r) {
    for (const mapfix::Pose& pose : poses) {
      const auto t0 = Clock::now();
      const mapfix::Status s = lines.compute(view, pose, &out);
      const auto t1 = Clock::now();
      if (!mapfix::ok(s)) std::fprintf(stderr, "compute: %s\n", mapfix::statusString(s));
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      segments += out.size();
    }
  }
  std::nth_element(ms.begin(), ms.begin() + std::ptrdiff_t(ms.size() / 2), ms.end());
  return {ms[ms.size() / 2], segments / (std::size_t(runs) * poses.size())};
}

bool loadCastle(mapfix::io::SceneData* scene, std::vector<mapfix::Pose>* poses) {
  const std::string dir = std::string(MAPFIX_VISP_DATA) + "/mbt-depth/Castle-simu/";
  Eigen::Matrix4d cube;
  cube << -1, 0, 0, -0.2, 0, 0, 1, 0.12, 0, 1, 0, -0.15, 0, 0, 0, 1;
  mapfix::io::ModelLoadOptions options;
  options.scene.up = mapfix::upVector(mapfix::UpAxis::kPosY);
  mapfix::io::LoadError error;
  if (!mapfix::io::loadModel({{dir + "Models/chateau.cao"}, {dir + "Models/cube.cao", cube}}, options, scene, &error)) {
    std::fprintf(stderr, "%s\n", error.toString().c_str());
    return false;
  }
  for (int i = 1; i <= 40; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "CameraPose/Camera_%03d.txt", i);
    std::ifstream in(dir + name);
    Eigen::Matrix4d m;
    for (int j = 0; j < 16; ++j) in >> m(j / 4, j % 4);
    if (!in) return false;
    poses->push_back(mapfix::Pose::fromMatrix(m));
  }
  return true;
}

// One building: a box on the ground whose walls and roof are n x n grids of triangle pairs.
void building(std::ostringstream& obj, int* base, const Eigen::Vector3d& lo, const Eigen::Vector3d& size, int n) {
  const Eigen::Vector3d x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  // Origin and two edge vectors per face, u x v outward.
  const Eigen::Vector3d faces[5][3] = {{lo, x, z},     {lo + x, y, z}, {lo + x + y, -x, z},
                                       {lo + y, -y, z}, {lo + z, x, y}};
  for (const auto& f : faces) {
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        const Eigen::Vector3d p = f[0] + f[1] * (double(i) / n) + f[2] * (double(j) / n);
        obj << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const int v00 = *base + j * (n + 1) + i + 1, v10 = v00 + 1, v01 = v00 + n + 1, v11 = v01 + 1;
        obj << "f " << v00 << " " << v10 << " " << v11 << "\nf " << v00 << " " << v11 << " " << v01 << "\n";
      }
    }
    *base += (n + 1) * (n + 1);
  }
}

// 20 x 20 buildings, 20 m square, 10-45 m tall, 30 m apart: 400 x 5 faces x 50 = 100,000 triangles.
bool makeCity(mapfix::io::SceneData* scene) {
  std::ostringstream obj;
  int base = 0;
  std::uint32_t seed = 12345;
  for (int by = 0; by < 20; ++by) {
    for (int bx = 0; bx < 20; ++bx) {
      seed = seed * 1664525u + 1013904223u;
      const double height = 10 + 35 * double(seed >> 8) / double(1u << 24);
      building(obj, &base, Eigen::Vector3d(bx * 30.0, by * 30.0, 0), Eigen::Vector3d(20, 20, height), 5);
    }
  }
  mapfix::io::SceneBuilder builder;
  mapfix::io::LoadError error;
  if (!mapfix::io::parseObj(obj.str(), "city.obj", Eigen::Matrix4d::Identity(), {}, &builder, &error)) {
    std::fprintf(stderr, "%s\n", error.toString().c_str());
    return false;
  }
  mapfix::io::SceneOptions options;
  options.up = Eigen::Vector3d::UnitZ();
  *scene = builder.finish(options);
  return true;
}

// camera_T_model of a camera at `eye` looking at `target`, level (z up), x right, y down.
mapfix::Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d r = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d d = f.cross(r);
  Eigen::Matrix3d rot;
  rot.row(0) = r;
  rot.row(1) = d;
  rot.row(2) = f;
  return mapfix::Pose(rot, -rot * eye);
}

}  // namespace

int main() {
  mapfix::io::SceneData castle;
  std::vector<mapfix::Pose> castle_poses;
  if (!loadCastle(&castle, &castle_poses)) return 1;
  mapfix::io::SceneData city;
  if (!makeCity(&city)) return 1;
  std::printf("Castle-simu: %zu triangles, %zu model edges; city: %zu triangles, %zu faces, %zu model edges\n",
              castle.triangles.size(), castle.edges.size(), city.triangles.size(), city.faces.size(),
              city.edges.size());
  // Oblique views from 60 m outside the grid's corner, several headings across it.
  std::vector<mapfix::Pose> city_poses;
  for (int i = 0; i < 5; ++i) {
    city_poses.push_back(lookAt(Eigen::Vector3d(-60, -60 + 20 * i, 60), Eigen::Vector3d(150 + 30 * i, 150, 0)));
  }
  for (double scale : {0.25, 0.5, 1.0}) {
    mapfix::VisibleLinesConfig config;
    config.depth_scale = scale;
    config.up_model = mapfix::upVector(mapfix::UpAxis::kPosY);
    const Result c = timeCompute(castle, castle_poses, vga(700), config, 25);
    config.up_model = Eigen::Vector3d::UnitZ();
    const Result b = timeCompute(city, city_poses, vga(500), config, 10);
    std::printf("depth scale %.2f: Castle-simu 640x480 median %.3f ms (%zu segments; target 0.5 ms), "
                "100k-triangle city median %.3f ms (%zu segments; target 5 ms)\n",
                scale, c.median_ms, c.segments, b.median_ms, b.segments);
  }
  return 0;
}
