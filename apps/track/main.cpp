// mapfix-track: incremental model-based tracking of an image sequence against a 3D model.
// See trackUsage() and docs/TRACKER.md.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "alloc_count.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/tracker_config_file.hpp"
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
  std::vector<io::GpsSample> gps;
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
  if (!o.gps.empty() && !io::loadGpsCsv(o.gps, &run->gps, error)) return false;
  if (o.init_auto) return true;  // the localizer gives the first pose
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

const char* gpsColumn(const TrackOutput& t) { return t.gps_fused ? "fused" : t.gps_rejected ? "refused" : "none"; }

void writeRow(std::FILE* out, int frame, const TrackOutput& t, double ms) {
  std::fprintf(out, "%d,%s", frame, trackStatusName(t.status));
  const Pose& p = t.camera_T_model;
  for (int r = 0; r < 3; ++r) {
    std::fprintf(out, ",%.10g,%.10g,%.10g,%.10g", p.rotation(r, 0), p.rotation(r, 1), p.rotation(r, 2), p.translation(r));
  }
  const double rot_std_deg = std::sqrt(std::max(0.0, t.covariance.topLeftCorner<3, 3>().trace())) * 180.0 / 3.14159265358979;
  const double pos_std_m = std::sqrt(std::max(0.0, t.covariance.bottomRightCorner<3, 3>().trace()));
  std::fprintf(out, ",%.4f,%d,%d,%d,%.6g,%.6g,%s,%s,%d,%.4g,%d,%d,%.1f,%d,%d,%s,%.4g\n", ms, t.inlier_lines, t.matched_segments,
               t.visible_lines, pos_std_m, rot_std_deg, statusString(t.rejection), statusString(t.resection.status),
               t.resection.iterations, t.mahalanobis_ratio, t.hypotheses_tested, t.hypotheses_accepted, t.shift_px,
               t.from_hypothesis ? 1 : 0, t.texture_points, gpsColumn(t), t.gps_test_ratio);
  if (std::getenv("MAPFIX_TRACK_DEBUG") != nullptr) {
    const Pose& c = t.candidate;
    std::fprintf(stderr, "candidate %d", frame);
    for (int r = 0; r < 3; ++r) std::fprintf(stderr, " %.10g %.10g %.10g %.10g", c.rotation(r, 0), c.rotation(r, 1), c.rotation(r, 2), c.translation(r));
    std::fprintf(stderr, " | %.6g %.6g %.6g\n", t.std_dev.position_3d_m, t.std_dev.rotation_camera_rad.maxCoeff(), t.resection.sigma0_sq);
  }
}

void progress(std::size_t done, std::size_t total, TrackStatus status) {
  const int width = 30;
  const int filled = int(double(done) / double(total) * width);
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu %-9s", filled, "##############################", width - filled, "", done,
               total, trackStatusName(status));
  if (done == total) std::fprintf(stderr, "\n");
}

// The tracker and what feeds it, set up once before the first frame.
struct Session {
  Intrinsics k;
  TrackerConfig config;
  std::vector<std::uint8_t> arena_memory;
  std::unique_ptr<Tracker> tracker = std::make_unique<Tracker>();
  std::unique_ptr<io::AutoStart> auto_start;  // --init auto
  std::int64_t period_us = 0;
  std::vector<io::GreyImage> preloaded;
  std::vector<double> times;
  std::vector<TrackStatus> statuses;
  std::size_t allocations = 0;
  int starts = 0;  // (re)starts by the localizer
  bool has_tracked = false;  // last_tracked is set (--init auto on a tile set follows it)
  Pose last_tracked;
  int gps_fused = 0, gps_refused = 0;  // --gps fixes the tracker fused / its gate refused
  double noisy_ahrs_deg = 0.0;         // > 0: the --ahrs increments scatter past what the filter trusts
};

bool fail(const std::string& what) {
  std::fprintf(stderr, "\nmapfix-track: %s\n", what.c_str());
  return false;
}

// --init auto's database: without --near, a tile set is loaded around the first GPS fix (a board
// with a degraded GPS still knows which tiles it is in); a single file ignores the estimate.
io::LocateDbSource databaseSource(const Run& run) {
  io::LocateDbSource source = run.options.db_source;
  if (source.near_set || run.gps.empty()) return source;
  source.near_set = true;
  source.north_m = run.gps.front().p_level.x();
  source.east_m = run.gps.front().p_level.y();
  std::printf("mapfix-track: --init auto: the first GPS fix (frame %d, %.2f,%.2f) is the position estimate\n",
              run.gps.front().frame, source.north_m, source.east_m);
  return source;
}

bool setUp(const Run& run, Session* s, std::string* error) {
  const TrackOptions& o = run.options;
  io::GreyImage first;
  if (!io::readGrey(run.frames.front().path, &first, error)) return false;
  s->k = o.intrinsics;
  s->k.width = first.width;
  s->k.height = first.height;
  io::AutoStartOptions locate;  // locate.* keys of the --config file
  if (!o.config.empty() && !io::loadTrackerConfig(o.config, &s->config, &locate, error)) return false;
  // The map's declared accuracy decides the exact-map checks unless the file does (auto_start.hpp).
  if (locate.given.count(io::kExactMapKey) == 0) locate.exact_map = !(s->config.map_sigma_m > 0);
  s->config.visible.up_model = upVector(o.up);
  s->config.ekf.level_R_model = levelRModel(o.up);
  s->arena_memory.resize(Tracker::arenaBytes(s->config, s->k));
  Arena arena(s->arena_memory.data(), s->arena_memory.size());
  const Status st = s->tracker->init(s->config, Camera(s->k), run.scene.view(), arena);
  if (!ok(st)) {
    *error = std::string("tracker init: ") + statusString(st);
    return false;
  }
  s->period_us = std::int64_t(1e6 / o.fps);
  if (o.init_auto) {
    s->auto_start = std::make_unique<io::AutoStart>();
    s->auto_start->setScene(
        run.scene.view());  // locate.edge_check_ratio: the tracker's model is the database's
    if (!s->auto_start->init(databaseSource(run), s->k, locate, error)) return false;
    if (!s->auto_start->exactMapNote().empty())
      std::printf("mapfix-track: --init auto: %s\n", s->auto_start->exactMapNote().c_str());
    const io::LocateTileReport& tiles = s->auto_start->tiles();
    if (tiles.tiled) std::printf("mapfix-track: --init auto: %s\n", tiles.summary().c_str());
    if (const io::TileReloader* r = s->auto_start->tileReloader())
      std::printf("mapfix-track: --init auto: tile reloads without allocation: %s\n", r->sizing().c_str());
    return true;
  }
  if (!ok(s->tracker->start(std::int64_t(run.frames.front().number) * s->period_us, run.init_pose,
                            startCovariance(s->config, run.init_pose)))) {
    *error = "the initial pose is not usable";
    return false;
  }
  return true;
}

// The lowest and highest frame number of the run (a directory's frames need not be in order).
std::pair<int, int> frameNumberRange(const std::vector<io::FrameRef>& frames) {
  std::pair<int, int> range{frames.front().number, frames.front().number};
  for (const io::FrameRef& f : frames) {
    range.first = std::min(range.first, f.number);
    range.second = std::max(range.second, f.number);
  }
  return range;
}

// A log noisier than ekf.attitude_increment_std_deg trusts it to (ahrsTooNoisyForIncrementStd)
// leaves right poses refused by the gate: the frames come out `predicted` with nothing else wrong
// (docs/TRACKER.md "Frames left predicted by a noisy --ahrs": Castle-simu frames 1-5 with 1 degree
// of white AHRS noise, tracked 1, predicted 4, streamed or preloaded alike). Said before the first
// frame and again in the summary, so that it is not taken for a tracker or camera fault. The whole
// log is known here (kNoisyAhrsLogSamples); mapfix-node, deciding while the stream comes, waits for
// kNoisyAhrsStreamSamples.
void warnNoisyAhrs(const Run& run, Session* s) {
  if (run.ahrs.empty()) return;
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  const std::pair<int, int> range = frameNumberRange(run.frames);
  const IncrementScatter scatter = io::ahrsIncrementScatter(run.ahrs, range.first, range.second);
  if (!ahrsTooNoisyForIncrementStd(s->config.ekf, scatter, kNoisyAhrsLogSamples)) return;
  const double floor_deg = s->config.ekf.attitude_increment_std_rad * kRadToDeg;
  const double scatter_deg = scatter.stdRad() * kRadToDeg;
  s->noisy_ahrs_deg = scatter_deg;
  std::fprintf(stderr,
               "mapfix-track: warning: --ahrs %s: its frame-to-frame attitude increments scatter by %.2f "
               "degree per axis (%d samples), %.1f times the %.2f degree ekf.attitude_increment_std_deg the "
               "prediction trusts them to: right poses are likely refused by the gate and left `predicted`. "
               "Put `ekf.attitude_increment_window = 30` in a --config file (the filter then weighs the "
               "increments by their measured noise; docs/TRACKER.md).\n",
               run.options.ahrs.c_str(), scatter_deg, scatter.samples(), scatter_deg / floor_deg, floor_deg);
}

bool preload(const Run& run, Session* s, std::string* error) {
  if (!run.options.preload) return true;
  for (const io::FrameRef& f : run.frames) {
    s->preloaded.emplace_back();
    if (!io::readGrey(f.path, &s->preloaded.back(), error)) return false;
  }
  return true;
}

template <typename Sample>
const Sample* sampleFor(const std::vector<Sample>& samples, int frame) {
  for (const Sample& a : samples) {
    if (a.frame == frame) return &a;
  }
  return nullptr;
}

// A lost tracker on a tile set loaded around --near: the tiles around its last tracked position
// (the estimate follows the flight; nothing is reloaded while that is in the same tiles).
void followTiles(const Run& run, Session* s) {
  const Eigen::Vector3d p = levelRModel(run.options.up) * s->last_tracked.originOfInverse();
  bool reloaded = false;
  std::string error;
  if (!s->auto_start->moveTo(p.x(), p.y(), &reloaded, &error))
    std::fprintf(stderr, "mapfix-track: --init auto: keeping the loaded tiles: %s\n", error.c_str());
  else if (reloaded)
    std::printf("mapfix-track: --init auto: lost near %.2f,%.2f: %s\n", p.x(), p.y(),
                s->auto_start->tiles().summary().c_str());
}

const RollPitchYaw* ahrsFor(const Run& run, int frame) {
  const io::AhrsSample* a = sampleFor(run.ahrs, frame);
  return a != nullptr ? &a->rpy_rad : nullptr;
}

// --init auto: before the first pose and after `lost`, ask the localizer; a located frame
// (re)starts the tracker there. A rejected frame is not an error: the next one is tried.
bool maybeLocate(const Run& run, const io::FrameRef& f, ConstImageU8 image, Session* s) {
  if (!s->auto_start) return true;
  const bool lost = !s->statuses.empty() && s->statuses.back() == TrackStatus::kLost;
  if (s->tracker->started() && !lost) return true;
  const std::size_t n = s->statuses.size();
  const bool newly_lost = lost && (n < 2 || s->statuses[n - 2] != TrackStatus::kLost);
  if (newly_lost && s->has_tracked) followTiles(run, s);  // once a loss, not every lost frame
  const RollPitchYaw* rpy = ahrsFor(run, f.number);
  if (rpy == nullptr) return true;  // no gravity for this frame: cannot locate it
  Pose pose;
  Matrix6d cov;
  std::string error;
  if (!s->auto_start->locate(image, *rpy, &pose, &cov, &error)) return error.empty() || fail(error);
  if (!ok(s->tracker->start(std::int64_t(f.number) * s->period_us, pose, cov))) return true;
  ++s->starts;
  return true;
}

bool trackFrame(const Run& run, std::size_t i, Session* s, io::GreyImage* scratch, std::FILE* out) {
  const TrackOptions& o = run.options;
  const io::FrameRef& f = run.frames[i];
  std::string error;
  if (!o.preload && !io::readGrey(f.path, scratch, &error)) return fail(error);
  const io::GreyImage& g = o.preload ? s->preloaded[i] : *scratch;
  if (g.width != s->k.width || g.height != s->k.height) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %dx%d, the sequence is %dx%d", f.path.c_str(), g.width, g.height, s->k.width,
                  s->k.height);
    return fail(buf);
  }
  TrackInput input;
  input.image = ConstImageU8(g.pixels.data(), g.width, g.height);
  input.t_us = std::int64_t(f.number) * s->period_us;
  if (!maybeLocate(run, f, input.image, s)) return false;
  TrackOutput result;
  double ms = 0.0;
  if (s->tracker->started()) {  // else not located yet: the row says `init`
    Eigen::Matrix3d level_R_camera;
    if (const RollPitchYaw* rpy = ahrsFor(run, f.number)) {
      level_R_camera = cameraRLevel(*rpy).transpose();
      input.level_R_camera_ahrs = &level_R_camera;
    }
    GpsFix fix;
    if (const io::GpsSample* gps = sampleFor(run.gps, f.number)) {
      fix = gpsFixFromLevel(gps->p_level, gps->sigma_h_m, gps->sigma_v_m, s->config.ekf.level_R_model);
      input.gps = &fix;
    }
    const std::size_t alloc_before = heapAllocations();
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = s->tracker->track(input, &result);
    ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    s->allocations += heapAllocations() - alloc_before;
    if (!ok(st)) return fail("frame " + std::to_string(f.number) + ": " + statusString(st));
    s->times.push_back(ms);
    s->gps_fused += result.gps_fused ? 1 : 0;
    s->gps_refused += result.gps_rejected ? 1 : 0;
  }
  s->statuses.push_back(result.status);
  if (result.status == TrackStatus::kTracked) {
    s->has_tracked = true;
    s->last_tracked = result.camera_T_model;
  }
  writeRow(out, f.number, result, ms);
  if (o.overlay_dir.empty()) return true;
  char name[64];
  std::snprintf(name, sizeof name, "/overlay_%04d.png", f.number);
  return writeOverlay(o.overlay_dir + name, input.image, *s->tracker, result, &error) || fail("--overlay: " + error);
}

void printSummary(const Run& run, const Session& s) {
  std::printf("mapfix-track: %zu frames: %s; track_ms median %.3f p99 %.3f; heap allocations while tracking: %zu -> %s\n",
              run.frames.size(), statusCounts(s.statuses).c_str(), percentile(s.times, 0.5), percentile(s.times, 0.99),
              s.allocations, run.options.out.c_str());
  if (s.noisy_ahrs_deg > 0.0) {
    std::printf(
        "mapfix-track: --ahrs increments scatter by %.2f degree, past "
        "ekf.attitude_increment_std_deg: see the warning above (ekf.attitude_increment_window)\n",
        s.noisy_ahrs_deg);
  }
  if (!run.options.gps.empty()) {
    std::printf("mapfix-track: --gps: %zu fixes read, %d fused, %d refused by the gate\n", run.gps.size(), s.gps_fused,
                s.gps_refused);
  }
  if (s.auto_start) {
    std::printf("mapfix-track: --init auto: %d frames sent to the localizer, %d located, %d (re)starts\n",
                s.auto_start->attempts(), s.auto_start->located(), s.starts);
  }
}

int track(const Run& run) {
  const TrackOptions& o = run.options;
  Session s;
  std::string error;
  if (!setUp(run, &s, &error) || !preload(run, &s, &error)) {
    std::fprintf(stderr, "mapfix-track: %s\n", error.c_str());
    return 1;
  }
  warnNoisyAhrs(run, &s);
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
                    "hypotheses_accepted,shift_px,from_hypothesis,texture_points,gps,gps_ratio\n");
  const bool tty = !o.quiet && isatty(2);
  io::GreyImage scratch;
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    if (!trackFrame(run, i, &s, &scratch, out)) {
      std::fclose(out);
      return 1;
    }
    if (tty) progress(i + 1, run.frames.size(), s.statuses.back());
  }
  std::fclose(out);
  printSummary(run, s);
  return 0;
}

}  // namespace
}  // namespace mapfix::apps

int main(int argc, char** argv) {
  using namespace mapfix::apps;
  Run run;
  std::string error;
  if (argc == 2 && std::string(argv[1]) == "--config-keys") {
    std::printf("%s", mapfix::io::describeTrackerConfig(mapfix::TrackerConfig()).c_str());
    std::printf("# --init auto: the localizer (defaults of io::AutoStartOptions)\n%s",
                mapfix::io::describeAutoStartOptions(mapfix::io::AutoStartOptions(), "locate.").c_str());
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
