#include "node_runner.hpp"

#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <vector>

#include "alloc_count.hpp"
#include "mapfix/bench/stats.hpp"
#include "mapfix/hal/camera.hpp"
#include "mapfix/io/tracker_config_file.hpp"
#include "node.hpp"
#include "tracker_source.hpp"

namespace mapfix::bench {
namespace {

// The sequence's frames as a camera: zero-copy views, capture time = CLOCK_MONOTONIC when handed
// out (or the paced schedule), -EPIPE after the last frame.
class PreloadedCamera final : public hal::CameraSource {
 public:
  PreloadedCamera(const Sequence& s, double paced_hz) : s_(s), period_ns_(paced_hz > 0 ? std::int64_t(1e9 / paced_hz) : 0) {}
  int open(const hal::CameraConfig&) override {
    open_ = true;
    next_ = 0;
    t0_ns_ = wallNs();
    return 0;
  }
  void close() override { open_ = false; }
  bool isOpen() const override { return open_; }
  int acquire(int, hal::CameraFrame* out) override {
    if (next_ >= s_.frames.size()) return -EPIPE;
    if (period_ns_ > 0) {
      const std::int64_t due = t0_ns_ + std::int64_t(next_) * period_ns_;
      const timespec ts{time_t(due / 1000000000), long(due % 1000000000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    }
    out->luma = s_.frames[next_].view();
    out->t_capture_ns = wallNs();
    out->sequence = next_;
    out->slot = int(next_);
    ++next_;
    return 1;
  }
  int release(const hal::CameraFrame&) override { return 0; }
  const char* backendName() const override { return "preloaded"; }
  int width() const override { return s_.intrinsics.width; }
  int height() const override { return s_.intrinsics.height; }
  hal::PixelFormat format() const override { return hal::PixelFormat::kGrey; }

 private:
  const Sequence& s_;
  std::int64_t period_ns_;
  std::int64_t t0_ns_ = 0;
  std::size_t next_ = 0;
  bool open_ = false;
};

// The calling thread's scheduler statistics: ns on a CPU and ns runnable on a run queue (Linux
// /proc/thread-self/schedstat; zeros where it does not exist). open/read: no heap allocation.
struct SchedStat {
  std::int64_t run_ns = 0, wait_ns = 0;
};
SchedStat threadSchedStat() {
  SchedStat s;
  const int fd = ::open("/proc/thread-self/schedstat", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return s;
  char text[128];
  const ssize_t n = ::read(fd, text, sizeof text - 1);
  ::close(fd);
  if (n <= 0) return s;
  text[n] = '\0';
  long long run = 0, wait = 0;
  if (std::sscanf(text, "%lld %lld", &run, &wait) == 2) s = {run, wait};
  return s;
}

// Time stamps of the first capture and of each processed frame; allocation count after warm-up;
// the processing thread's scheduler statistics at its first and last frame. Runs on the node's
// threads: records into storage sized before the run.
class Probe final : public node::NodeProbe {
 public:
  explicit Probe(std::uint64_t frames) : frames_(frames) {}
  void captured(std::uint64_t n) override {
    if (n == 1) first_capture_ns_ = wallNs();
  }
  void processed(std::uint64_t n, const node::PoseEstimate*) override {
    last_done_ns_ = wallNs();
    if (n == 1) {
      first_done_ns_ = last_done_ns_;
      first_cpu_ms_ = threadMs();
      first_sched_ = threadSchedStat();
    }
    last_cpu_ms_ = threadMs();
    if (n == frames_) last_sched_ = threadSchedStat();  // the last frame of an unpaced run
    if (n == NodeRun::kWarmupFrames) warm_allocations_ = apps::heapAllocations();
    end_allocations_ = apps::heapAllocations();
  }
  std::uint64_t frames_;
  std::int64_t first_capture_ns_ = 0, first_done_ns_ = 0, last_done_ns_ = 0;
  double first_cpu_ms_ = 0, last_cpu_ms_ = 0;  // of the processing thread
  SchedStat first_sched_, last_sched_;
  std::size_t warm_allocations_ = 0, end_allocations_ = 0;
};

// Shares of the processing thread's span from its first to its last frame (frames 2..n).
void splitWallTime(const Probe& p, NodeRun* out) {
  const double span = double(p.last_done_ns_ - p.first_done_ns_);
  if (!(span > 0) || p.last_sched_.run_ns == 0) return;
  const double run = double(p.last_sched_.run_ns - p.first_sched_.run_ns);
  const double wait = double(p.last_sched_.wait_ns - p.first_sched_.wait_ns);
  out->running_pct = 100.0 * run / span;
  out->waiting_for_cpu_pct = 100.0 * wait / span;
  out->asleep_pct = std::max(0.0, 100.0 - out->running_pct - out->waiting_for_cpu_pct);
}

node::NodeConfig benchConfig(const Sequence& s, int threads, double paced_hz) {
  node::NodeConfig cfg;
  cfg.camera = "preloaded";
  cfg.capture.width = s.intrinsics.width;
  cfg.capture.height = s.intrinsics.height;
  cfg.capture.fps = 0;
  cfg.fx = s.intrinsics.fx, cfg.fy = s.intrinsics.fy, cfg.cx = s.intrinsics.cx, cfg.cy = s.intrinsics.cy;
  cfg.model_up = upAxisString(s.up);
  cfg.pose_source = "tracker";
  cfg.uart.clear();
  cfg.threads = threads;
  // Unpaced, every frame is processed (throughput); paced like a camera, the node's default: a
  // frame that finds the ring full is dropped, so latency does not grow without bound.
  cfg.drop_when_full = paced_hz > 0;
  cfg.health_hz = 0.2;         // one health line per 5 s at most
  return cfg;
}

}  // namespace

bool runNode(const Sequence& s, int threads, double paced_hz, NodeRun* out, std::string* error) {
  const node::NodeConfig cfg = benchConfig(s, threads, paced_hz);
  const node::OutputFrames frames = node::makeOutputFrames(cfg.mount_rpy_deg, cfg.lever_arm_m, s.up);
  auto poses = std::make_unique<node::TrackerPoseSource>();
  TrackerConfig tracker_config;  // the sequence's tracker.cfg, as initTracker applies it
  if (!s.tracker_config.empty() && !io::loadTrackerConfig(s.tracker_config, &tracker_config, error)) return false;
  if (!poses->init(s.scene, s.intrinsics, s.up, frames, tracker_config, error)) return false;
  poses->restart(s.init_pose);
  std::atomic<bool> stop{false};
  // The node holds its latency histogram inline (400 kB): on the heap, not the stack.
  auto node_ptr = std::make_unique<node::Node>(cfg, std::make_unique<PreloadedCamera>(s, paced_hz), std::move(poses),
                                               frames, &stop);
  node::Node& n = *node_ptr;
  Probe probe(s.frames.size());
  n.setProbe(&probe);
  if (n.run() != 0) {
    *error = s.name + ": mapfix-node pipeline failed";
    return false;
  }
  const node::NodeCounters c = n.counters();
  *out = NodeRun();
  out->threads = threads;
  out->paced_hz = paced_hz;
  out->frames = c.processed;
  out->poses_out = c.poses_out;
  out->dropped = c.dropped;
  const double span_s = double(probe.last_done_ns_ - probe.first_capture_ns_) * 1e-9;
  out->fps = span_s > 0 ? double(c.processed) / span_s : 0.0;
  const double cpu_ms = probe.last_cpu_ms_ - probe.first_cpu_ms_;
  out->cpu_fps = c.processed > 1 && cpu_ms > 0 ? double(c.processed - 1) / (cpu_ms * 1e-3) : 0.0;
  out->latency_p50_ms = n.latency().quantileMs(0.5);
  out->latency_p99_ms = n.latency().quantileMs(0.99);
  out->latency_max_ms = n.latency().maxMs();
  out->steady_allocations = probe.end_allocations_ - probe.warm_allocations_;
  splitWallTime(probe, out);
  return true;
}

}  // namespace mapfix::bench
