// mapfix-bench-pipeline: the tracker's per-frame cost on preloaded sequences.
//  (a) stage breakdown (stages.hpp: every stage timed once per frame on the tracker's inputs),
//  (b) end-to-end Tracker::track() per frame, median / p99 / max, against ViSP's edge tracker on the
//      same frames in the same run, interleaved frame by frame (ratio),
//  (c) heap allocations per track() call (operator new counted, apps/track/alloc_count) and peak RSS,
//  (d) the node's two-thread pipeline against one thread (node_runner.hpp; mapfix-node as a child).
//
//   mapfix-bench-pipeline [--sequences castle,cube,NAME=SIMDIR,...] [--reps N] [--max-frames N] [--no-visp] [--data DIR] [--source DIR]
//                         [--json FILE]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "alloc_count.hpp"  // apps/track: the counting operator new, reused
#include "mapfix/bench/report.hpp"
#include "mapfix/io/tracker_config_file.hpp"
#include "sequences.hpp"
#include "stages.hpp"
#ifdef MAPFIX_BENCH_HAVE_VISP
#include "visp_run.hpp"
#endif
#ifdef MAPFIX_BENCH_HAVE_NODE
#include "node_runner.hpp"
#endif

namespace mapfix::bench {
namespace {

struct Options {
  std::vector<std::string> sequences{"castle", "cube"};
  int reps = 3;
  bool visp = true;
  bool node = true;
  double paced_hz = 30.0;
  SequenceOptions load;
  std::string name;  // of the report, when not "pipeline"
  bool check = false;  // exit 3 unless every sequence tracked a frame with no heap allocation in track()
};

struct TrackerRun {
  TrackerConfig config;
  std::vector<std::uint8_t> memory;
  Arena arena;
  std::unique_ptr<Tracker> tracker = std::make_unique<Tracker>();
  Matrix6d cov0 = Matrix6d::Zero();
};

std::int64_t frameTimeUs(const Sequence& s, std::size_t i) { return std::int64_t(double(s.numbers[i]) * 1e6 / s.fps); }

// As mapfix-track sets the tracker up: the model's up axis, the sequence's --config file, one arena,
// the configured start covariance.
bool initTracker(const Sequence& s, TrackerRun* run) {
  std::string error;
  if (!s.tracker_config.empty() && !io::loadTrackerConfig(s.tracker_config, &run->config, &error)) {
    std::fprintf(stderr, "mapfix-bench-pipeline: %s: %s\n", s.name.c_str(), error.c_str());
    return false;
  }
  run->config.visible.up_model = upVector(s.up);
  run->config.ekf.level_R_model = levelRModel(s.up);
  run->memory.resize(Tracker::arenaBytes(run->config, s.intrinsics));
  run->arena = Arena(run->memory.data(), run->memory.size());
  run->cov0 = startCovariance(run->config, s.init_pose);
  const Status st = run->tracker->init(run->config, Camera(s.intrinsics), s.scene.view(), run->arena);
  if (!ok(st)) std::fprintf(stderr, "mapfix-bench-pipeline: %s: tracker init: %s\n", s.name.c_str(), statusString(st));
  return ok(st);
}

bool restart(const Sequence& s, TrackerRun* run) {
  if (ok(run->tracker->start(frameTimeUs(s, 0), s.init_pose, run->cov0))) return true;
  std::fprintf(stderr, "mapfix-bench-pipeline: %s: the initial pose is not usable\n", s.name.c_str());
  return false;
}

struct FrameCost {
  double cpu_ms = 0, wall_ms = 0;
  std::size_t allocations = 0;
  TrackStatus status = TrackStatus::kInit;
};

bool trackFrame(const Sequence& s, std::size_t i, TrackerRun* run, FrameCost* cost) {
  if (s.frames[i].width != s.intrinsics.width || s.frames[i].height != s.intrinsics.height) {
    std::fprintf(stderr, "mapfix-bench-pipeline: %s: frame size differs from the first\n", s.paths[i].c_str());
    return false;
  }
  TrackInput input;
  input.image = s.frames[i].view();
  input.t_us = frameTimeUs(s, i);
  TrackOutput out;
  const std::size_t a0 = apps::heapAllocations();
  const double c0 = threadMs(), w0 = wallMs();
  const Status st = run->tracker->track(input, &out);
  cost->wall_ms = wallMs() - w0;
  cost->cpu_ms = threadMs() - c0;
  cost->allocations = apps::heapAllocations() - a0;
  cost->status = out.status;
  if (!ok(st)) std::fprintf(stderr, "mapfix-bench-pipeline: %s: track: %s\n", s.paths[i].c_str(), statusString(st));
  return ok(st);
}

// (a) and (c): one pass, the stage probe on the filter state each frame starts from.
bool stagePass(const Sequence& s, TrackerRun* run, Report* report) {
  StageProbe probe;
  if (!probe.init(run->config, Camera(s.intrinsics), s.scene.view())) {
    std::fprintf(stderr, "mapfix-bench-pipeline: %s: stage probe init failed\n", s.name.c_str());
    return false;
  }
  if (!restart(s, run)) return false;
  std::vector<double> stage[kStageCount];
  std::size_t max_alloc = 0, total_alloc = 0, tracked = 0;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const PoseEkf before = run->tracker->ekf();
    FrameCost c;
    if (!trackFrame(s, i, run, &c)) return false;
    max_alloc = std::max(max_alloc, c.allocations);
    total_alloc += c.allocations;
    tracked += c.status == TrackStatus::kTracked;
    StageTimes t;
    probe.measure(s.frames[i].view(), frameTimeUs(s, i), before, &t);
    for (int k = 0; k < kStageCount; ++k)
      if (t[std::size_t(k)] >= 0.0) stage[k].push_back(t[std::size_t(k)]);
  }
  const std::string group = "stage breakdown, " + s.name + " (thread CPU ms, one pass of each stage)";
  for (int k = 0; k < kStageCount; ++k)
    report->add(s.name + "/stage/" + stageKey(Stage(k)), group, stageName(Stage(k)), "ms", summarize(stage[k]));
  const std::string mem = "heap and memory, " + s.name;
  report->addValue(s.name + "/allocations_max_per_frame", mem, "heap allocations in one track() call, max over frames",
                   "count", double(max_alloc)).target("value", "<=", 0.0);
  report->addValue(s.name + "/allocations_total", mem, "heap allocations in all track() calls", "count",
                   double(total_alloc)).target("value", "<=", 0.0);
  report->addValue(s.name + "/tracker_arena", mem, "tracker arena (all per-frame memory)", "MiB",
                   double(run->memory.size()) / (1024.0 * 1024.0));
  report->addValue(s.name + "/tracked", "tracking outcome, " + s.name, "frames tracked / frames", "%",
                   100.0 * double(tracked) / double(s.frames.size()));
  std::printf("%s: stage pass over %zu frames, %zu tracked, heap allocations in track(): %zu (max %zu per frame)\n",
              s.name.c_str(), s.frames.size(), tracked, total_alloc, max_alloc);
  return true;
}

struct Samples {
  std::vector<double> cpu, wall;
  void add(double c, double w) {
    cpu.push_back(c);
    wall.push_back(w);
  }
};

// ViSP's edge tracker on the sequence's frames, or nothing (a build without ViSP, a sequence ViSP
// has no set-up for, --no-visp): then every call is a no-op.
class Anchor {
 public:
  bool load(const Sequence& s, const std::string& root, std::string* error);
  bool start();
  void track(std::size_t frame, Samples* out);
  bool active() const { return active_; }

 private:
  bool active_ = false;
#ifdef MAPFIX_BENCH_HAVE_VISP
  VispDataset dataset_;
  VispTracker tracker_;
  vpHomogeneousMatrix init_;
  std::vector<vpImage<unsigned char>> frames_;
#endif
};

#ifdef MAPFIX_BENCH_HAVE_VISP
bool Anchor::load(const Sequence& s, const std::string& root, std::string* error) {
  if (!vispDataset(s.visp_name, root, &dataset_) || !readVispInitPose(dataset_, &init_)) {
    *error = "no ViSP data set for " + s.name;
    return false;
  }
  if (!tracker_.load(dataset_, "edge", error)) return false;
  for (const io::GreyImage& g : s.frames) {
    frames_.emplace_back(unsigned(g.height), unsigned(g.width));
    std::copy(g.pixels.begin(), g.pixels.end(), frames_.back().bitmap);
  }
  active_ = true;
  return true;
}
bool Anchor::start() { return !active_ || tracker_.start(frames_[0], init_); }
void Anchor::track(std::size_t frame, Samples* out) {
  if (!active_) return;
  const double c0 = threadMs(), w0 = wallMs();
  if (tracker_.track(frames_[frame]) >= 0.0) out->add(threadMs() - c0, wallMs() - w0);
}
#else
bool Anchor::load(const Sequence&, const std::string&, std::string* error) {
  *error = "this build has no ViSP";
  return false;
}
bool Anchor::start() { return true; }
void Anchor::track(std::size_t, Samples*) {}
#endif

void reportEndToEnd(const Sequence& s, const Samples& ours, const Samples& visp, Report* report) {
  const std::string group = "end to end per frame, " + s.name + " (same run, interleaved frame by frame)";
  const bool anchor = !visp.cpu.empty();
  Result& cpu = report->add(s.name + "/track_cpu", group, "mapfix Tracker::track(), thread CPU", "ms", summarize(ours.cpu));
  if (anchor) cpu.ratioTo(s.name + "/visp_edge_cpu");
  if (anchor && s.name == "castle") cpu.target("ratio", "<=", 1.0);
  Result& wall = report->add(s.name + "/track_wall", group, "mapfix Tracker::track(), wall", "ms", summarize(ours.wall));
  if (anchor) wall.ratioTo(s.name + "/visp_edge_wall");
  // The node's frames per second follow the mean, which the slow frames (lost, hypothesis search) pull
  // above the median.
  report->addValue(s.name + "/track_cpu_mean", group, "mapfix Tracker::track(), thread CPU, mean", "ms",
                   summarize(ours.cpu).mean);
  if (!anchor) return;
  report->add(s.name + "/visp_edge_cpu", group, "ViSP 3.5 vpMbGenericTracker edge track(), thread CPU", "ms",
              summarize(visp.cpu));
  report->add(s.name + "/visp_edge_wall", group, "ViSP 3.5 vpMbGenericTracker edge track(), wall", "ms",
              summarize(visp.wall));
}

// (b): reps passes over the sequence, ours then ViSP's edge tracker on each frame.
bool endToEnd(const Sequence& s, const Options& o, TrackerRun* run, Report* report) {
  Samples ours, visp_samples;
  Anchor visp;
  std::string error;
  if (o.visp && !s.visp_name.empty() && !visp.load(s, o.load.visp_root, &error))
    std::fprintf(stderr, "mapfix-bench-pipeline: no ViSP anchor: %s\n", error.c_str());
  for (int rep = 0; rep < o.reps; ++rep) {
    if (!restart(s, run) || !visp.start()) return false;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      FrameCost c;
      if (!trackFrame(s, i, run, &c)) return false;
      ours.add(c.cpu_ms, c.wall_ms);
      visp.track(i, &visp_samples);
    }
  }
  reportEndToEnd(s, ours, visp_samples, report);
  const Stats so = summarize(ours.cpu), sv = summarize(visp_samples.cpu);
  std::printf("%s: track() median %.3f ms mean %.3f p99 %.3f max %.3f (thread CPU, %zu calls)", s.name.c_str(),
              so.median, so.mean, so.p99, so.max, so.n);
  if (sv.n > 0) std::printf("; ViSP edge median %.3f ms p99 %.3f; ratio %.2f", sv.median, sv.p99, so.median / sv.median);
  std::printf("\n");
  return true;
}

#ifdef MAPFIX_BENCH_HAVE_NODE
void reportNode(const Sequence& s, const NodeRun (&runs)[2][2], Report* report) {
  const std::string group = "end to end, " + s.name + ": mapfix-node pipeline (tracker, no link), 1 vs 2 threads";
  for (int t = 0; t < 2; ++t) {
    const NodeRun& fast = runs[t][0];
    const NodeRun& paced = runs[t][1];
    const std::string key = s.name + "/node_" + std::to_string(fast.threads) + "t";
    const std::string what = std::to_string(fast.threads) + (fast.threads == 1 ? " thread" : " threads");
    Result& fps = report->addValue(key + "_fps", group, what + ": throughput, frames back to back", "fps", fast.fps);
    if (t == 1) fps.ratioTo(s.name + "/node_1t_fps").target("value", ">=", 200.0);
    Result& cpu_fps = report->addValue(key + "_cpu_fps", group, what + ": throughput by the processing thread's CPU time",
                                       "fps", fast.cpu_fps);
    if (t == 1) cpu_fps.target("value", ">=", 200.0);
    const std::string span = what + ", frames back to back: processing thread's time ";
    report->addValue(key + "_running", group, span + "running", "%", fast.running_pct);
    report->addValue(key + "_waiting_for_cpu", group, span + "runnable, waiting for a core (other processes)", "%",
                     fast.waiting_for_cpu_pct);
    report->addValue(key + "_asleep", group, span + "asleep (waiting for a frame)", "%", fast.asleep_pct);
    Stats lat;
    lat.n = std::size_t(paced.frames);
    lat.median = paced.latency_p50_ms, lat.p99 = paced.latency_p99_ms, lat.max = paced.latency_max_ms;
    char hz[32];
    std::snprintf(hz, sizeof hz, "%.0f Hz", paced.paced_hz);
    report->add(key + "_latency", group, what + ": frame in to pose out, camera at " + hz, "ms", lat);
    report->addValue(key + "_dropped", group, what + ": frames dropped at " + hz + " (ring full)", "count",
                     double(paced.dropped));
    report->addValue(key + "_allocations", group,
                     what + ": heap allocations after " + std::to_string(NodeRun::kWarmupFrames) + " frames (whole process)",
                     "count", double(fast.steady_allocations + paced.steady_allocations))
        .target("value", "<=", 0.0);
  }
}

// (d): threads 1 and 2, each unpaced (throughput) and paced (latency).
bool nodeRuns(const Sequence& s, const Options& o, Report* report) {
  NodeRun runs[2][2];
  for (int t = 0; t < 2; ++t)
    for (int p = 0; p < 2; ++p) {
      std::string error;
      if (!runNode(s, t + 1, p == 0 ? 0.0 : o.paced_hz, &runs[t][p], &error)) {
        std::fprintf(stderr, "mapfix-bench-pipeline: %s\n", error.c_str());
        return false;
      }
    }
  reportNode(s, runs, report);
  std::printf("%s: node 1 thread %.0f fps, 2 threads %.0f fps (%.0f by processing CPU time); at %.0f Hz frame-in to pose-out p50 %.2f p99 %.2f max "
              "%.2f ms (2 threads); steady-state allocations %zu\n",
              s.name.c_str(), runs[0][0].fps, runs[1][0].fps, runs[1][0].cpu_fps, o.paced_hz, runs[1][1].latency_p50_ms,
              runs[1][1].latency_p99_ms, runs[1][1].latency_max_ms, runs[1][0].steady_allocations);
  for (const NodeRun (&r)[2] : runs)
    std::printf("%s: %d thread(s) back to back, processing thread: running %.0f %%, waiting for a core %.0f %%, asleep %.0f %%\n",
                s.name.c_str(), r[0].threads, r[0].running_pct, r[0].waiting_for_cpu_pct, r[0].asleep_pct);
  return true;
}
#endif

// --check: every sequence tracked something, and track() never allocated.
bool functional(const Options& o, const Report& report) {
  bool good = true;
  for (const std::string& spec : o.sequences) {
    const std::string name = spec.substr(0, spec.find('='));
    const Result* allocs = report.find(name + "/allocations_total");
    const Result* tracked = report.find(name + "/tracked");
    const bool fine = allocs && tracked && allocs->value == 0.0 && tracked->value > 0.0;
    std::printf("check %s: %s\n", name.c_str(), fine ? "ok" : "FAILED (no frame tracked, or track() allocated)");
    good = good && fine;
  }
  return good;
}

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--check") {
      o->check = true;
      continue;
    }
    if (k == "--no-visp" || k == "--no-node") {
      (k == "--no-visp" ? o->visp : o->node) = false;
      continue;
    }
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (k == "--sequences") {
      o->sequences.clear();
      for (std::size_t a = 0, b; a <= v.size(); a = b + 1) {
        b = v.find(',', a);
        if (b == std::string::npos) b = v.size();
        if (b > a) o->sequences.push_back(v.substr(a, b - a));
      }
    } else if (k == "--reps") o->reps = std::max(1, std::atoi(v.c_str()));
    else if (k == "--max-frames") o->load.max_frames = std::atoi(v.c_str());
    else if (k == "--data") o->load.visp_root = v;
    else if (k == "--name") o->name = v;
    else if (k == "--source") o->load.source_root = v;
    else return false;
  }
  return true;
}

int usage() {
  std::fprintf(stderr,
               "usage: mapfix-bench-pipeline [--sequences castle,cube,NAME=SIMDIR,...]\n"
               "       [--reps N] [--max-frames N] [--no-visp] [--no-node] [--paced-hz HZ]\n"
               "       [--data DIR] [--source DIR] [--name REPORT] [--check] [--json FILE]\n");
  return 2;
}

}  // namespace
}  // namespace mapfix::bench

int main(int argc, char** argv) {
  using namespace mapfix::bench;
  Report report("pipeline", argc, argv);
  std::string json, error;
  takeJsonFlag(&argc, argv, &json);
  Options o;
  o.load.visp_root = MAPFIX_VISP_DATA;
  o.load.source_root = MAPFIX_SOURCE_DIR;
  if (!parse(argc, argv, &o)) return usage();
  if (!o.name.empty()) report.setBench(o.name);
  std::printf("%s\n", describe(report.machine()).c_str());
  for (const std::string& spec : o.sequences) {
    Sequence s;
    TrackerRun run;
    if (!loadSequence(spec, o.load, &s, &error)) {
      std::fprintf(stderr, "mapfix-bench-pipeline: %s\n", error.c_str());
      return 1;
    }
    if (!initTracker(s, &run) || !stagePass(s, &run, &report) || !endToEnd(s, o, &run, &report)) {
      return 1;
    }
#ifdef MAPFIX_BENCH_HAVE_NODE
    if (o.node && !nodeRuns(s, o, &report)) return 1;
#endif
  }
  report.addValue("peak_rss", "process", "peak resident set size (preloaded frames, ViSP, everything)", "MiB",
                  peakRssMiB());
  report.note("frames preloaded; thread CPU time unless the row says wall; ViSP interleaved frame by frame with ours");
  report.note("simulated flights (NAME=DIR): the perturbed map, with DIR/tracker.cfg when there (scripts/bench.sh "
              "writes the survey's map.sigma_m, as the main job), for Tracker::track() and the node alike");
  if (!json.empty() && !report.write(json, &error)) {
    std::fprintf(stderr, "mapfix-bench-pipeline: %s\n", error.c_str());
    return 1;
  }
  return o.check && !functional(o, report) ? 3 : 0;
}
