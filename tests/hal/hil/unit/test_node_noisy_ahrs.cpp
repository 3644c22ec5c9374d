// mapfix-node warns of a noisy autopilot attitude as mapfix-track warns of a noisy --ahrs log
// (docs/TRACKER.md "Frames left predicted by a noisy --ahrs"): with ekf.attitude_increment_window =
// 0 the tracker trusts each frame-to-frame increment to 0.15 degree, and an attitude noisier than
// twice that leaves right poses refused. The node says so once, in its log and to the autopilot.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "alloc_counter.hpp"
#include "castle_sim_frames.hpp"
#include "mapfix_test.hpp"
#include "temp_file.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr char kLogLine[] = "mapfix-node: warning: the autopilot's attitude (ATTITUDE)";
constexpr char kNotice[] = "mapfix: noisy AHRS, set attitude_increment_window";

// Everything written to stderr while alive (the node's log), read back by text().
class StderrCapture {
 public:
  StderrCapture() : path_(test::writeTempFile("")) {
    std::fflush(stderr);
    saved_ = ::dup(2);
    std::FILE* f = std::fopen(path_.c_str(), "w");
    ::dup2(::fileno(f), 2);
    std::fclose(f);
  }
  ~StderrCapture() { restore(); }
  std::string text() {
    restore();
    std::stringstream ss;
    ss << std::ifstream(path_).rdbuf();
    return ss.str();
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::string path_;
  int saved_ = -1;
};

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// White noise of `noise_deg` on each angle (uniform, so the same on every standard library).
struct Noise {
  double noise_deg = 0.0;
  std::uint64_t state = 11;
  double next() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (2.0 * double(state >> 11) / double(1ULL << 53) - 1.0) * 1.7320508075688772 * noise_deg * kDeg;
  }
};

struct AhrsRun {
  int notices = 0;
  std::size_t steady_allocs = 0;
  double scatter_deg = 0.0;
  int samples = 0;
  int poses = 0;  // frames sent (tracked)
  bool warned = false;
  std::string log;
};

// The Castle-simu flight's first `frames` frames (past its reversal at frame 39) with the autopilot
// attitude carrying `noise_deg` of white noise; the node's notices, log and per-frame allocations.
// every: a new ATTITUDE message every `every` frames (the frames between reuse the last one).
bool runWithAttitude(double noise_deg, int frames, const std::string& tracker_config, AhrsRun* run, int every = 1) {
  std::unique_ptr<SimFrames> sim = castleFrames(tracker_config);
  if (!sim) return false;
  auto* source = dynamic_cast<TrackerPoseSource*>(sim->parts.poses.get());
  REQUIRE(source != nullptr);
  Noise noise{noise_deg};
  StderrCapture capture;
  AutopilotState ap;
  for (int k = 0; k < frames; ++k) {
    REQUIRE(sim->render(std::uint64_t(k)));
    if (k % every == 0) ap = autopilotAttitude(*sim, RollPitchYaw{noise.next(), noise.next(), noise.next()});
    PoseEstimate est;
    const std::size_t before = test::threadAllocationCount();
    const int r = source->process(sim->slot, ap, &est);
    REQUIRE(r >= 0);
    run->poses += r == 1;
    const char* notice = source->takeNotice();
    if (k >= 5) run->steady_allocs += test::threadAllocationCount() - before;
    run->notices += notice != nullptr && std::string(notice) == kNotice;
  }
  run->log = capture.text();
  run->scatter_deg = source->attitudeIncrementScatter().stdRad() / kDeg;
  run->samples = source->attitudeIncrementScatter().samples();
  run->warned = source->warnedNoisyAhrs();
  return true;
}

}  // namespace

TEST_CASE("noisy autopilot attitude: warned once, naming the key; an exact one and window > 0 are not") {
  constexpr int kFrames = 60;
  AhrsRun noisy, exact, windowed;
  if (!runWithAttitude(1.0, kFrames, "", &noisy)) return;
  REQUIRE(runWithAttitude(0.0, kFrames, "", &exact));
  REQUIRE(runWithAttitude(1.0, kFrames, test::writeTempFile("ekf.attitude_increment_window = 30\n"), &windowed));
  MESSAGE("increment scatter: 1 degree noise " << noisy.scatter_deg << " deg (" << noisy.samples
                                               << " samples), exact " << exact.scatter_deg << " deg ("
                                               << exact.samples << " samples); poses sent: noisy "
                                               << noisy.poses << ", exact " << exact.poses << ", noisy with window 30 "
                                               << windowed.poses << " of " << kFrames);
  MESSAGE("the node's log with the noisy attitude: " << noisy.log);
  // 1 degree of white noise: increments of sqrt(2) degree, far past the 0.3 degree bound; said once
  // (the estimate stops at the warning, after the 20 samples it waits for).
  CHECK(noisy.warned);
  CHECK(noisy.samples == kNoisyAhrsStreamSamples);
  CHECK(noisy.scatter_deg > 2.0 * 0.15);
  CHECK(noisy.notices == 1);
  CHECK(count(noisy.log, kLogLine) == 1);
  CHECK(count(noisy.log, "ekf.attitude_increment_window = 30") == 1);
  CHECK(count(noisy.log, "reused the ATTITUDE") == 0);  // a new message every frame
  // The exact attitude (float precision) through the reversal: its motion alone stays under the bound.
  CHECK_FALSE(exact.warned);
  CHECK(exact.samples == kFrames - 2);
  CHECK(exact.scatter_deg < 2.0 * 0.15);
  CHECK(exact.notices == 0);
  CHECK(count(exact.log, kLogLine) == 0);
  // The advice already taken: no warning.
  CHECK_FALSE(windowed.warned);
  CHECK(windowed.notices == 0);
  CHECK(count(windowed.log, kLogLine) == 0);
  // The watch, and the warning itself, allocate nothing on the frame thread.
  CHECK(noisy.steady_allocs == 0);
  CHECK(exact.steady_allocs == 0);
  CHECK(windowed.steady_allocs == 0);
}

TEST_CASE("noisy autopilot attitude: an ATTITUDE stream slower than the camera is named as the cause") {
  // The exact attitude, a new message every third frame (10 Hz at 30 fps, 72 ms old at most: used).
  AhrsRun slow;
  if (!runWithAttitude(0.0, 60, "", &slow, 3)) return;
  MESSAGE("increment scatter, exact attitude every third frame: " << slow.scatter_deg << " deg (" << slow.samples
                                                                 << " samples), " << slow.poses << " poses sent of 60; log: " << slow.log);
  // Measured, not asserted: what the window does for it.
  AhrsRun slow_windowed;
  REQUIRE(runWithAttitude(0.0, 60, test::writeTempFile("ekf.attitude_increment_window = 30\n"), &slow_windowed, 3));
  MESSAGE("with ekf.attitude_increment_window = 30: " << slow_windowed.poses << " poses sent of 60");
  CHECK_FALSE(slow_windowed.warned);
  CHECK(slow.warned);
  CHECK(count(slow.log, kLogLine) == 1);
  CHECK(count(slow.log, "reused the ATTITUDE of the frame before") == 1);
  CHECK(slow.steady_allocs == 0);
}
