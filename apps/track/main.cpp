// mapfix-track: incremental model-based tracking of an image sequence against a 3D model.
// See trackUsage() and docs/TRACKER.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "alloc_count.hpp"
#include "config_file.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/track/tracker.hpp"
#include "overlay.hpp"
#include "track_cli.hpp"

namespace mapfix::apps {
namespace {

struct Run {
  TrackOptions options;
  io::SceneData scene;
  std::vector<io::FrameRef> frames;
  std::vector<io::AhrsSample> ahrs;
  Pose init_pose;
};

bool prepare(Run* run, std::string* error) {
  const TrackOptions& o = run->options;
  io::ModelLoadOptions load;
  load.scene.up = upVector(o.up);
  io::LoadError le;
  if (!io::loadModel(o.models, load, &run->scene, &le)) {
    *error = "model: " + le.toString();
    return false;
  }
  for (const io::UnsupportedPrimitive& u : run->scene.unsupported) {
    std::fprintf(stderr, "mapfix-track: %s:%d: %s '%s' is not supported and is not used\n", u.where.file.c_str(),
                 u.where.line, u.kind.c_str(), u.name.c_str());
  }
  if (run->scene.edges.empty()) {
    *error = "model has no edges to track";
    return false;
  }
  if (!io::listFrames(o.frames, o.first, o.last, &run->frames, error)) return false;
  if (!o.ahrs.empty() && !io::loadAhrsCsv(o.ahrs, &run->ahrs, error)) return false;
  return io::loadInitPose(o.init_pose, &run->init_pose, error);
}

std::string statusCounts(const std::vector<TrackStatus>& statuses) {
  int n[4] = {0, 0, 0, 0};
  for (TrackStatus s : statuses) ++n[int(s)];
  char buf[160];
  std::snprintf(buf, sizeof buf, "tracked %d, predicted %d, lost %d, init %d", n[1], n[2], n[3], n[0]);
  return buf;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

void writeRow(std::FILE* out, int frame, const TrackOutput& t, double ms) {
  std::fprintf(out, "%d,%s", frame, trackStatusName(t.status));
  const Pose& p = t.camera_T_model;
  for (int r = 0; r < 3; ++r) {
    std::fprintf(out, ",%.10g,%.10g,%.10g,%.10g", p.rotation(r, 0), p.rotation(r, 1), p.rotation(r, 2), p.translation(r));
  }
  const double rot_std_deg = std::sqrt(std::max(0.0, t.covariance.topLeftCorner<3, 3>().trace())) * 180.0 / 3.14159265358979;
  const double pos_std_m = std::sqrt(std::max(0.0, t.covariance.bottomRightCorner<3, 3>().trace()));
  std::fprintf(out, ",%.4f,%d,%d,%d,%.6g,%.6g,%s,%s,%d,%.4g,%d,%d,%.1f,%d\n", ms, t.inlier_lines, t.matched_segments,
               t.visible_lines, pos_std_m, rot_std_deg, statusString(t.rejection), statusString(t.resection.status),
               t.resection.iterations, t.mahalanobis_ratio, t.hypotheses_tested, t.hypotheses_accepted, t.shift_px,
               t.from_hypothesis ? 1 : 0);
  if (std::getenv("MAPFIX_TRACK_DEBUG") != nullptr) {
    const Pose& c = t.candidate;
    std::fprintf(stderr, "candidate %d", frame);
    for (int r = 0; r < 3; ++r) std::fprintf(stderr, " %.10g %.10g %.10g %.10g", c.rotation(r, 0), c.rotation(r, 1), c.rotation(r, 2), c.translation(r));
    std::fprintf(stderr, " | %.6g %.6g %.6g\n", t.std_dev.position_3d_m, t.std_dev.rotation_camera_rad.maxCoeff(), t.resection.sigma0_sq);
  }
}

void progress(std::size_t done, std::size_t total, const TrackOutput& t) {
  const int width = 30;
  const int filled = int(double(done) / double(total) * width);
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu %-9s", filled, "##############################", width - filled, "", done,
               total, trackStatusName(t.status));
  if (done == total) std::fprintf(stderr, "\n");
}

int track(Run& run) {
  const TrackOptions& o = run.options;
  std::string error;
  io::GreyImage first;
  if (!io::readGrey(run.frames.front().path, &first, &error)) {
    std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
    return 1;
  }
  Intrinsics k = o.intrinsics;
  k.width = first.width;
  k.height = first.height;
  const Camera camera(k);
  TrackerConfig config;
  if (!o.config.empty() && !loadTrackerConfig(o.config, &config, &error)) {
    std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
    return 1;
  }
  config.visible.up_model = upVector(o.up);
  config.ekf.level_R_model = levelRModel(o.up);
  std::vector<std::uint8_t> arena_memory(Tracker::arenaBytes(config, k));
  Arena arena(arena_memory.data(), arena_memory.size());
  auto tracker = std::make_unique<Tracker>();
  Status s = tracker->init(config, camera, run.scene.view(), arena);
  if (!ok(s)) {
    std::fprintf(stderr, "mapfix-track: tracker init: %s\n", statusString(s));
    return 1;
  }
  Matrix6d cov0 = Matrix6d::Zero();
  const double dist = std::max(run.init_pose.translation.norm(), 0.1);
  const double rot_var = config.start_rotation_std_rad * config.start_rotation_std_rad;
  const double pos_var = std::pow(config.start_relative_position_std * dist, 2);
  cov0.diagonal() << rot_var, rot_var, rot_var, pos_var, pos_var, pos_var;
  const auto period_us = std::int64_t(1e6 / o.fps);
  if (!ok(tracker->start(std::int64_t(run.frames.front().number) * period_us, run.init_pose, cov0))) {
    std::fprintf(stderr, "mapfix-track: the initial pose is not usable\n");
    return 1;
  }
  if (!o.overlay_dir.empty() && ::mkdir(o.overlay_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "mapfix-track: --overlay %s: %s\n", o.overlay_dir.c_str(), std::strerror(errno));
    return 1;
  }
  std::FILE* out = std::fopen(o.out.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "mapfix-track: cannot write %s\n", o.out.c_str());
    return 1;
  }
  std::fprintf(out, "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,track_ms,inlier_lines,matched_segments,"
                    "visible_lines,pos_std_m,rot_std_deg,rejection,resection,iterations,gate_ratio,hypotheses_tested,"
                    "hypotheses_accepted,shift_px,from_hypothesis\n");
  std::vector<io::GreyImage> preloaded;
  if (o.preload) {
    for (const io::FrameRef& f : run.frames) {
      preloaded.emplace_back();
      if (!io::readGrey(f.path, &preloaded.back(), &error)) {
        std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
        return 1;
      }
    }
  }
  const bool tty = !o.quiet && isatty(2);
  std::vector<double> times;
  std::vector<TrackStatus> statuses;
  std::size_t allocations = 0;
  io::GreyImage image;
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    const io::FrameRef& f = run.frames[i];
    if (!o.preload && !io::readGrey(f.path, &image, &error)) {
      std::fprintf(stderr, "\nmapfix-track: %s\n", error.c_str());
      std::fclose(out);
      return 1;
    }
    const io::GreyImage& g = o.preload ? preloaded[i] : image;
    if (g.width != k.width || g.height != k.height) {
      std::fprintf(stderr, "\nmapfix-track: %s: %dx%d, the sequence is %dx%d\n", f.path.c_str(), g.width, g.height,
                   k.width, k.height);
      std::fclose(out);
      return 1;
    }
    TrackInput input;
    input.image = ConstImageU8(g.pixels.data(), g.width, g.height);
    input.t_us = std::int64_t(f.number) * period_us;
    Eigen::Matrix3d level_R_camera;
    for (const io::AhrsSample& a : run.ahrs) {
      if (a.frame == f.number) {
        level_R_camera = cameraRLevel(a.rpy_rad).transpose();
        input.level_R_camera_ahrs = &level_R_camera;
      }
    }
    TrackOutput result;
    const std::size_t alloc_before = heapAllocations();
    const auto t0 = std::chrono::steady_clock::now();
    s = tracker->track(input, &result);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    allocations += heapAllocations() - alloc_before;
    if (!ok(s)) {
      std::fprintf(stderr, "\nmapfix-track: frame %d: %s\n", f.number, statusString(s));
      std::fclose(out);
      return 1;
    }
    times.push_back(ms);
    statuses.push_back(result.status);
    writeRow(out, f.number, result, ms);
    if (!o.overlay_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "/overlay_%04d.png", f.number);
      if (!writeOverlay(o.overlay_dir + name, input.image, *tracker, result, &error)) {
        std::fprintf(stderr, "\nmapfix-track: --overlay: %s\n", error.c_str());
        std::fclose(out);
        return 1;
      }
    }
    if (tty) progress(i + 1, run.frames.size(), result);
  }
  std::fclose(out);
  std::printf("mapfix-track: %zu frames: %s; track_ms median %.3f p99 %.3f; heap allocations while tracking: %zu -> %s\n",
              run.frames.size(), statusCounts(statuses).c_str(), percentile(times, 0.5), percentile(times, 0.99),
              allocations, o.out.c_str());
  return 0;
}

}  // namespace
}  // namespace mapfix::apps

int main(int argc, char** argv) {
  using namespace mapfix::apps;
  Run run;
  std::string error;
  if (argc == 2 && std::string(argv[1]) == "--config-keys") {
    std::printf("%s", describeTrackerConfig(mapfix::TrackerConfig()).c_str());
    return 0;
  }
  if (!parseTrackOptions(argc, argv, &run.options, &error)) {
    if (!error.empty()) std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
    std::fprintf(stderr, "%s", trackUsage());
    return error.empty() ? 0 : 2;
  }
  if (!prepare(&run, &error)) {
    std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
    return 1;
  }
  return track(run);
}
