// mapfix-bench-visible-lines: time of VisibleLines::compute() (depth buffer of the faces, 3D
// clipping, hidden-line sampling) for
//   1. Castle-simu (chateau.cao + parts + placed cube.cao) at the 40 ground-truth poses, 640x480;
//   2. a generated city block grid of 100,000 triangles (400 buildings, tessellated walls and
//      roofs as TIN exports have them), seen obliquely from 60 m with the whole grid in view,
//      with the default configuration (vertex cache), without the vertex cache, and with
//      back-face culling (the city is closed, so culling changes no output: the bench checks that
//      all three give the same segments to the bit).
// Targets (issue 3): <= 0.5 ms and <= 5 ms. One thread; thread CPU time per call (the machine is
// shared: wall time also counts other processes' turns), at depth-buffer scales 0.25, 0.5, 1.
//
//   mapfix-bench-visible-lines [--runs N] [--scale S] [--dump FILE] [--json FILE]
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mapfix/bench/report.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/obj.hpp"
#include "mapfix/model/visible_lines.hpp"

namespace {

mapfix::Intrinsics vga(double f) {
  mapfix::Intrinsics k;
  k.fx = k.fy = f;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return k;
}

using Segments = std::vector<mapfix::VisibleSegment>;

struct Timing {
  std::vector<double> cpu_ms;   // per compute() call
  std::vector<Segments> first;  // the segments of the first pass, per pose
};

// Thread CPU time of `runs` passes over all poses, one sample per compute() call.
Timing timeCompute(const mapfix::io::SceneData& scene, const std::vector<mapfix::Pose>& poses,
                   const mapfix::Intrinsics& k, const mapfix::VisibleLinesConfig& config, int runs) {
  std::vector<unsigned char> memory(mapfix::VisibleLines::arenaBytes(k, config));
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::VisibleLines lines;
  Timing t;
  if (!mapfix::ok(lines.init(mapfix::Camera(k), config, &arena))) return t;
  static mapfix::FixedVector<mapfix::VisibleSegment, 65536> out;
  const mapfix::SceneView view = scene.view();
  for (int r = 0; r < runs; ++r) {
    for (const mapfix::Pose& pose : poses) {
      const double c0 = mapfix::bench::threadMs();
      const mapfix::Status s = lines.compute(view, pose, &out);
      t.cpu_ms.push_back(mapfix::bench::threadMs() - c0);
      if (!mapfix::ok(s)) std::fprintf(stderr, "compute: %s\n", mapfix::statusString(s));
      if (r == 0) t.first.emplace_back(out.begin(), out.end());
    }
  }
  return t;
}

bool sameSegments(const std::vector<Segments>& a, const std::vector<Segments>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t p = 0; p < a.size(); ++p) {
    if (a[p].size() != b[p].size()) return false;
    for (std::size_t i = 0; i < a[p].size(); ++i) {
      const mapfix::VisibleSegment &x = a[p][i], &y = b[p][i];
      if (x.edge != y.edge || x.uv[0] != y.uv[0] || x.uv[1] != y.uv[1] || x.p_model[0] != y.p_model[0] ||
          x.p_model[1] != y.p_model[1] || x.side != y.side)
        return false;
    }
  }
  return true;
}

std::size_t segmentsPerPose(const std::vector<Segments>& s) {
  std::size_t n = 0;
  for (const Segments& p : s) n += p.size();
  return s.empty() ? 0 : n / s.size();
}

void dumpSegments(const std::vector<Segments>& s, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return;
  for (std::size_t p = 0; p < s.size(); ++p) {
    for (const mapfix::VisibleSegment& seg : s[p]) {
      // %a: the exact doubles, so two builds' dumps compare to the bit
      std::fprintf(f, "%zu %u %a %a %a %a %a %a %a %a %a %a %d\n", p, seg.edge, seg.uv[0].x(), seg.uv[0].y(),
                   seg.uv[1].x(), seg.uv[1].y(), seg.p_model[0].x(), seg.p_model[0].y(), seg.p_model[0].z(),
                   seg.p_model[1].x(), seg.p_model[1].y(), seg.p_model[1].z(), int(seg.side));
    }
  }
  std::fclose(f);
}

bool loadCastle(mapfix::io::SceneData* scene, std::vector<mapfix::Pose>* poses) {
  const std::string dir = std::string(MAPFIX_VISP_DATA) + "/mbt-depth/Castle-simu/";
  Eigen::Matrix4d cube;
  cube << -1, 0, 0, -0.2, 0, 0, 1, 0.12, 0, 1, 0, -0.15, 0, 0, 0, 1;
  mapfix::io::ModelLoadOptions options;
  options.scene.up = mapfix::upVector(mapfix::UpAxis::kPosY);
  mapfix::io::LoadError error;
  if (!mapfix::io::loadModel({{dir + "Models/chateau.cao"}, {dir + "Models/cube.cao", cube}}, options, scene,
                             &error)) {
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
void building(std::ostringstream& obj, int* base, const Eigen::Vector3d& lo, const Eigen::Vector3d& size,
              int n) {
  const Eigen::Vector3d x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  // Origin and two edge vectors per face, u x v outward.
  const Eigen::Vector3d faces[5][3] = {
      {lo, x, z}, {lo + x, y, z}, {lo + x + y, -x, z}, {lo + y, -y, z}, {lo + z, x, y}};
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

struct Options {
  int runs = 10;          // passes over the city's poses (Castle-simu: 2.5 times as many)
  double only_scale = 0;  // only this depth scale (profiling)
  std::string dump_path;  // the city's segments at depth scale 0.5, default configuration
};

bool parseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      o->runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--scale" && i + 1 < argc) {
      o->only_scale = std::atof(argv[++i]);
    } else if (a == "--dump" && i + 1 < argc) {
      o->dump_path = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: mapfix-bench-visible-lines [--runs N] [--scale S] [--dump FILE] [--json FILE]\n");
      return false;
    }
  }
  return true;
}

struct Scenes {
  mapfix::io::SceneData castle, city;
  std::vector<mapfix::Pose> castle_poses, city_poses;
};

void addTiming(mapfix::bench::Report* report, const std::string& name, const std::string& group,
               const std::string& method, const Timing& t, double target_ms) {
  mapfix::bench::Result& r = report->add(name, group, method, "ms", mapfix::bench::summarize(t.cpu_ms));
  if (target_ms > 0) r.target("median", "<=", target_ms);
  const mapfix::bench::Stats st = mapfix::bench::summarize(t.cpu_ms);
  std::printf("%-46s %-34s median %7.3f ms  p99 %7.3f ms  (%zu segments per pose)\n", group.c_str(),
              method.c_str(), st.median, st.p99, segmentsPerPose(t.first));
}

// One depth scale: Castle-simu, then the city in its three configurations (interleaved per
// scale, so load drifts hit all alike). false when an optimisation changed the city's output.
bool benchScale(const Scenes& s, double scale, const Options& o, mapfix::bench::Report* report) {
  char tag[16];
  std::snprintf(tag, sizeof tag, "%.2f", scale);
  const std::string method = std::string("depth scale ") + tag;
  mapfix::VisibleLinesConfig config;
  config.depth_scale = scale;
  config.up_model = mapfix::upVector(mapfix::UpAxis::kPosY);
  const Timing castle = timeCompute(s.castle, s.castle_poses, vga(700), config, (o.runs * 5 + 1) / 2);
  addTiming(report, std::string("castle/") + tag, "visible lines, Castle-simu 640x480", method, castle,
            scale == 0.5 ? 0.5 : 0.0);
  config.up_model = Eigen::Vector3d::UnitZ();
  // The default configuration (its vertex cache holds the city's 72,000 vertices), the per-triangle
  // path without the cache, and the default with back-face culling (opt-in: closed models only).
  const Timing cached = timeCompute(s.city, s.city_poses, vga(500), config, o.runs);
  mapfix::VisibleLinesConfig uncached = config;
  uncached.max_cached_vertices = 0;
  const Timing plain = timeCompute(s.city, s.city_poses, vga(500), uncached, o.runs);
  config.cull_back_faces = true;
  const Timing culled = timeCompute(s.city, s.city_poses, vga(500), config, o.runs);
  const std::string group = "visible lines, 100k-triangle city 640x480";
  addTiming(report, std::string("city/") + tag, group, method + ", default (vertex cache)", cached,
            scale == 0.5 ? 5.0 : 0.0);
  addTiming(report, std::string("city_nocache/") + tag, group, method + ", no vertex cache", plain, 0.0);
  addTiming(report, std::string("city_cache_cull/") + tag, group, method + ", default + back-face culling",
            culled, 0.0);
  if (scale == 0.5 && !o.dump_path.empty()) dumpSegments(cached.first, o.dump_path);
  const bool same = sameSegments(plain.first, cached.first) && sameSegments(plain.first, culled.first);
  if (!same) std::printf("ERROR: the vertex cache or back-face culling changed the city's segments\n");
  return same;
}

}  // namespace

int main(int argc, char** argv) {
  mapfix::bench::Report report("visible_lines", argc, argv);
  std::string json;
  mapfix::bench::takeJsonFlag(&argc, argv, &json);
  Options options;
  if (!parseArgs(argc, argv, &options)) return 2;
  Scenes s;
  if (!loadCastle(&s.castle, &s.castle_poses) || !makeCity(&s.city)) return 1;
  std::printf("%s\n", mapfix::bench::describe(report.machine()).c_str());
  std::printf(
      "Castle-simu: %zu triangles, %zu model edges; city: %zu triangles, %zu vertices, %zu faces, %zu "
      "edges\n",
      s.castle.triangles.size(), s.castle.edges.size(), s.city.triangles.size(), s.city.vertices.size(),
      s.city.faces.size(), s.city.edges.size());
  // Oblique views from 60 m outside the grid's corner, several headings across it.
  for (int i = 0; i < 5; ++i) {
    s.city_poses.push_back(
        lookAt(Eigen::Vector3d(-60, -60 + 20 * i, 60), Eigen::Vector3d(150 + 30 * i, 150, 0)));
  }
  bool same = true;
  for (double scale : {0.25, 0.5, 1.0}) {
    if (options.only_scale <= 0 || scale == options.only_scale)
      same = benchScale(s, scale, options, &report) && same;
  }
  report.note("thread CPU time per compute() call; Castle-simu 40 poses x " +
              std::to_string((options.runs * 5 + 1) / 2) + ", city 5 poses x " +
              std::to_string(options.runs) + "; targets 0.5 ms and 5 ms (issue 3)");
  report.note(same
                  ? "default (vertex cache), no cache and back-face culling: city segments identical to the bit"
                  : "ERROR: vertex cache or back-face culling changed the city segments");
  report
      .addValue("city/identical_output", "visible lines, 100k-triangle city 640x480",
                "cache, no cache, culling: identical output (1 = yes)", "count", same ? 1.0 : 0.0)
      .target("value", ">=", 1.0);
  std::string error;
  if (!json.empty() && !report.write(json, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  return same ? 0 : 1;
}
