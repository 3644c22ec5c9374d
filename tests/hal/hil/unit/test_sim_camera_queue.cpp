// The simulator camera drops late frames like a V4L2 / libcamera stream of the same buffer count:
// after a slow render at most the queue's depth of late frames come (back to back, with their
// early capture stamps), the rest are gone (gaps in the sequence, counted), then it is live again.
// On a fake clock, so the figures are exact and the test holds under qemu; then the whole node on
// the real clock counts the camera's drops from the sequence gaps.
#include <unistd.h>

#include <atomic>
#include <vector>

#include "mapfix/hal/sim_camera.hpp"
#include "mapfix_test.hpp"
#include "node.hpp"

using namespace mapfix;
using namespace mapfix::hal;

namespace {
constexpr std::int64_t kMs = 1000000;
std::int64_t g_now_ns = 0;
std::int64_t fakeNow() { return g_now_ns; }
void fakeSleepUntil(std::int64_t t_ns) { g_now_ns = std::max(g_now_ns, t_ns); }
SimClock fakeClock() {
  SimClock clock;
  clock.now_ns = fakeNow;
  clock.sleep_until_ns = fakeSleepUntil;
  return clock;
}
CameraConfig paced(double fps, int buffers) {
  CameraConfig cfg;
  cfg.fps = fps;
  cfg.buffers = buffers;
  return cfg;
}

// Draws frame k in 1 ms of fake time (or no time on the real clock), except frames slow_first..slow_last,
// which take slow_ns (fake time, or a real sleep).
class TimedRenderer final : public FrameRenderer {
 public:
  TimedRenderer(std::uint64_t frames, std::uint64_t slow_first, std::uint64_t slow_last, std::int64_t slow_ns,
                bool fake_clock)
      : frames_(frames),
        slow_first_(slow_first),
        slow_last_(slow_last),
        slow_ns_(slow_ns),
        fake_(fake_clock) {}
  int width() const override { return 64; }
  int height() const override { return 48; }
  bool hasTruth() const override { return false; }
  std::uint64_t frameCount() const override { return frames_; }
  int render(std::uint64_t index, double, ImageU8 out, Pose*) override {
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) out.at(x, y) = std::uint8_t(index);
    const bool slow = index >= slow_first_ && index <= slow_last_;
    const std::int64_t ns = slow ? slow_ns_ : 1 * kMs;
    if (fake_)
      g_now_ns += ns;
    else if (slow)
      ::usleep(useconds_t(ns / 1000));
    return 0;
  }

 private:
  std::uint64_t frames_, slow_first_, slow_last_;
  std::int64_t slow_ns_;
  bool fake_;
};
}  // namespace

TEST_CASE("simulator camera: a slow render drops the frames a 4-buffer queue cannot hold") {
  g_now_ns = 1000 * kMs;
  TimedRenderer renderer(40, 10, 10, 100 * kMs, true);  // frame 10 takes 100 ms: ten frame periods
  SimCameraSource cam(&renderer, fakeClock());
  const CameraConfig cfg = paced(100, 4);  // a frame every 10 ms
  REQUIRE(cam.open(cfg) == 0);
  const std::int64_t t0 = g_now_ns;
  std::vector<std::uint64_t> sequence;
  std::vector<std::int64_t> stamp_after_due_ns, handed_out_ns;
  CameraFrame f;
  for (int r; (r = cam.acquire(1000, &f)) != -EPIPE;) {
    REQUIRE(r == 1);
    CHECK(f.luma.at(3, 2) == std::uint8_t(f.sequence));  // frame k's pixels, whenever it is drawn
    sequence.push_back(f.sequence);
    stamp_after_due_ns.push_back(f.t_capture_ns - (t0 + std::int64_t(f.sequence) * 10 * kMs));
    handed_out_ns.push_back(g_now_ns);
    REQUIRE(cam.release(f) == 0);
  }
  // Frames 11-20 are exposed while frame 10 is drawn (t 110-200 ms): 11-14 fill the four buffers,
  // 15-20 find none and are dropped. 11-14 come back to back, then the stream is live from 21.
  std::vector<std::uint64_t> expected;
  for (std::uint64_t k = 0; k <= 14; ++k) expected.push_back(k);
  for (std::uint64_t k = 21; k < 40; ++k) expected.push_back(k);
  CHECK(sequence == expected);
  CHECK(cam.dropped() == 6);
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    // The stamp: the exposure time, however long the drawing took (100 ms for frame 10).
    CHECK(stamp_after_due_ns[i] == 0);
  }
  // The four queued frames are handed out within 4 ms after frame 10 (the old catch-up delivered ten).
  CHECK(handed_out_ns[14] - handed_out_ns[10] == 4 * kMs);
}

TEST_CASE("simulator camera: fps 0 draws every frame on demand, nothing dropped") {
  g_now_ns = 0;
  TimedRenderer renderer(20, 5, 5, 500 * kMs, true);
  SimCameraSource cam(&renderer, fakeClock());
  const CameraConfig cfg = paced(0, 4);
  REQUIRE(cam.open(cfg) == 0);
  CameraFrame f;
  std::uint64_t n = 0;
  while (cam.acquire(10, &f) == 1) {
    CHECK(f.sequence == n++);
    REQUIRE(cam.release(f) == 0);
  }
  CHECK(n == 20);
  CHECK(cam.dropped() == 0);
}

TEST_CASE("simulator camera: a consumer that holds every buffer gets nothing new until it releases") {
  g_now_ns = 0;
  TimedRenderer renderer(0, 1, 0, 0, true);  // endless, 1 ms a frame
  SimCameraSource cam(&renderer, fakeClock());
  const CameraConfig cfg = paced(100, 2);
  REQUIRE(cam.open(cfg) == 0);
  CameraFrame a, b, c;
  REQUIRE(cam.acquire(100, &a) == 1);
  REQUIRE(cam.acquire(100, &b) == 1);
  // Both buffers held (t = 11 ms): frames 2-6, exposed at 20-60 ms, find no buffer and are dropped.
  CHECK(cam.acquire(50, &c) == 0);
  CHECK(g_now_ns == 61 * kMs);
  CHECK(cam.dropped() == 5);
  REQUIRE(cam.release(a) == 0);
  REQUIRE(cam.acquire(100, &c) == 1);
  CHECK(c.sequence == 7);  // exposed at 70 ms: the first frame with a free buffer
}

namespace {

// The node's counters after a 40-frame flight at 50 fps with 2 buffers whose frame `slow` takes 300 ms
// to draw (about 13 frames dropped after it); the ring never drops, so every drop is the camera's.
node::NodeCounters runSlowFrame(std::uint64_t slow, std::uint64_t* simulator_dropped) {
  TimedRenderer renderer(40, slow, slow, 300 * kMs, false);
  auto camera = std::make_unique<SimCameraSource>(&renderer);
  const SimCameraSource* sim = camera.get();
  node::NodeConfig cfg;
  cfg.capture.fps = 50;
  cfg.capture.buffers = 2;
  cfg.capture.width = 64, cfg.capture.height = 48;
  cfg.drop_when_full = false;
  cfg.capture_cpu = cfg.process_cpu = -1;
  std::atomic<bool> stop{false};
  node::Node n(cfg, std::move(camera), std::make_unique<node::NoPoseSource>(), node::OutputFrames(), &stop);
  REQUIRE(n.run() == 0);
  *simulator_dropped = sim->dropped();
  return n.counters();
}

}  // namespace

TEST_CASE("mapfix-node counts the simulator camera's drops at the end of the flight too") {
  // Frame 30 is slow: the frames after it are due at once, two fit the queue and are delivered, the
  // rest are dropped with no later frame whose sequence number would show the gap.
  std::uint64_t simulator_dropped = 0;
  const node::NodeCounters c = runSlowFrame(30, &simulator_dropped);
  MESSAGE("frames in " << c.frames_in << ", camera dropped " << c.camera_dropped << " (simulator "
                       << simulator_dropped << ")");
  CHECK(simulator_dropped >= 5);
  CHECK(c.camera_dropped == simulator_dropped);
  CHECK(c.frames_in + c.camera_dropped == 40);
}

TEST_CASE("mapfix-node counts the simulator camera's drops from its sequence gaps") {
  // Real clock: frame 5 takes 300 ms at 50 fps with 2 buffers, so about 13 frames are dropped.
  std::uint64_t simulator_dropped = 0;
  const node::NodeCounters c = runSlowFrame(5, &simulator_dropped);
  MESSAGE("frames in " << c.frames_in << ", camera dropped " << c.camera_dropped << " (simulator "
                       << simulator_dropped << "), ring dropped " << c.dropped);
  CHECK(simulator_dropped >= 5);
  CHECK(c.camera_dropped == simulator_dropped);
  CHECK(c.frames_in + c.camera_dropped == 40);
  CHECK(c.dropped == 0);
  CHECK(c.locate_dropped == 0);  // no localizer
}

namespace {
// A pose source whose "localizer" holds the processing thread for 100 ms on frames 5-7.
class SlowLocator final : public node::PoseSource {
 public:
  const char* name() const override { return "slow locator"; }
  bool locating() const override { return next_ >= 5 && next_ <= 7; }
  int process(const node::FrameSlot&, const node::AutopilotState&, node::PoseEstimate*) override {
    if (locating()) ::usleep(100000);
    ++next_;
    return 0;
  }

 private:
  int next_ = 0;
};
}  // namespace

TEST_CASE("mapfix-node counts the locates longer than a frame period and the frames dropped meanwhile") {
  TimedRenderer renderer(40, 1, 0, 0, false);  // 40 quick frames at 50 fps
  node::NodeConfig cfg;
  cfg.capture.fps = 50;
  cfg.capture.buffers = 2;
  cfg.capture.width = 64, cfg.capture.height = 48;
  cfg.ring_slots = 1;  // a 100 ms attempt fills the ring at once: the capture thread drops
  cfg.capture_cpu = cfg.process_cpu = -1;
  std::atomic<bool> stop{false};
  node::Node n(cfg, std::make_unique<SimCameraSource>(&renderer), std::make_unique<SlowLocator>(),
               node::OutputFrames(), &stop);
  REQUIRE(n.run() == 0);
  const node::NodeCounters c = n.counters();
  MESSAGE("slow locates " << c.slow_locates << ", dropped while locating " << c.locate_dropped << " (ring "
                          << c.dropped << ", camera " << c.camera_dropped << ")");
  CHECK(c.slow_locates == 3);  // 100 ms each, the frame period is 20 ms
  CHECK(c.locate_dropped >= 3);  // about 5 frames arrive during each attempt
  CHECK(c.locate_dropped <= c.dropped + c.camera_dropped);
}
