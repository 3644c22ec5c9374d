// mapfix-node's tile reloads off the frame loop (io::TileLoader in TrackerPoseSource): a lost
// tracker's tiles are read and merged on the loader thread while the frames go on with the loaded
// tiles, and swapped in at a frame boundary; a reload that fails its check keeps the loaded tiles
// and says so; requests are bounded (one in flight, the newest waiting); shutdown joins a load in
// flight. The loads are held by a test hook, so the assertions are on frame counts, not times.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>

#include "alloc_counter.hpp"
#include "node_setup.hpp"
#include "node_tiles_fixture.hpp"
#include "temp_file.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;
using namespace mapfix::node::test_tiles;

namespace {

// A before-load hook that holds each load until release() (or at most hold_ms, then records the
// timeout and lets it go), so the test knows a load is in flight while it feeds frames.
class HeldLoads {
  template <typename F>
  auto locked(F f) const {  // defined first: the accessors below deduce its type
    std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }

 public:
  explicit HeldLoads(double hold_ms) : hold_ms_(hold_ms) {}
  std::function<void(double, double)> hook() {
    return [this](double north_m, double east_m) { hold(north_m, east_m); };
  }
  bool waitEntered(int loads, double timeout_ms) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::duration<double, std::milli>(timeout_ms),
                             [&] { return entered_ >= loads; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }
  int entered() const { return locked([&] { return entered_; }); }
  int finished() const { return locked([&] { return finished_; }); }
  bool timedOut() const { return locked([&] { return timed_out_; }); }
  bool signalsBlocked() const { return locked([&] { return signals_blocked_; }); }
  std::vector<std::pair<double, double>> positions() const { return locked([&] { return at_; }); }

 private:
  void hold(double north_m, double east_m) {
    sigset_t mask;
    pthread_sigmask(SIG_BLOCK, nullptr, &mask);  // the loader's own mask
    std::unique_lock<std::mutex> lock(mutex_);
    signals_blocked_ = signals_blocked_ && sigismember(&mask, SIGINT) == 1 && sigismember(&mask, SIGTERM) == 1;
    at_.emplace_back(north_m, east_m);
    ++entered_;
    changed_.notify_all();
    if (!changed_.wait_for(lock, std::chrono::duration<double, std::milli>(hold_ms_), [&] { return released_; }))
      timed_out_ = true;
    ++finished_;
  }
  double hold_ms_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  int entered_ = 0, finished_ = 0;
  bool released_ = false, timed_out_ = false, signals_blocked_ = true;
  std::vector<std::pair<double, double>> at_;
};

// mapfix-track's crossing flight, frames 26 back to 1: started on frame 26's tile (n-2 e1, which
// locates none of frames 1-16), lens covered over frames 14-6, re-localized from the tile around
// the last tracked position (n-1 e1) once it is swapped in.
struct LostFlight {
  CastleNode c;
  NodeParts parts;
  TrackerPoseSource* source = nullptr;
  std::vector<std::uint8_t> blank = std::vector<std::uint8_t>(640 * 480, 64);
  io::SimAhrs ahrs{7, 30.0, 0.5, 40.0};
  explicit LostFlight(const std::string& stem) : c(stem) {
    std::string error;
    c.cfg.near_set = true;
    c.cfg.near_north_m = c.level(25).x(), c.cfg.near_east_m = c.level(25).y(), c.cfg.near_radius_m = 0.01;
    c.cfg.tracker_config_file = test::writeTempFile("ekf.lost_position_std_m = 0.05\n");
    REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
    ::unlink(c.cfg.tracker_config_file.c_str());
    source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
    REQUIRE(source->autoStart() != nullptr);
    REQUIRE(source->tileLoader().running());
  }
  // Processes flight frame k (Castle-simu frame 26 - k); the source's result.
  int frame(int k, PoseEstimate* est) {
    const std::size_t i = std::size_t(25 - k);
    FrameSlot slot = c.slot(i, std::uint64_t(k));
    if (i + 1 >= 6 && i + 1 <= 14) slot.luma = ImageU8(blank.data(), 640, 480);
    const AutopilotState ap =
        autopilotAttitude(ahrs.next(c.truth[i].camera_T_model.rotation, UpAxis::kPosY), parts.frames, slot.t_capture_ns);
    return source->process(slot, ap, est);
  }
  std::vector<std::string> loaded() const { return source->autoStart()->tiles().loaded; }
};

// SIGINT's handler (as mapfix-node's main installs one): which thread ran it.
std::atomic<bool> g_sigint_seen{false};
pthread_t g_sigint_thread;
void onSigint(int) {
  g_sigint_thread = pthread_self();
  g_sigint_seen.store(true);
}

// Flips one payload byte of a tile (same size: only its CRC check can tell).
void corruptTile(const std::string& path) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(0, std::ios::end);
  const std::streamoff at = f.tellg() / 2;
  f.seekg(at);
  char byte = 0;
  f.read(&byte, 1);
  byte = char(byte ^ 0x5a);
  f.seekp(at);
  f.write(&byte, 1);
}

}  // namespace

TEST_CASE("pose.db tiles: a lost tracker's tiles load on the loader thread while the frames go on, swapped in at a "
          "frame boundary, no heap allocation on the frame thread") {
  TempDir dir;
  const std::string stem = dir.path + "/castle";
  if (castleTilesOrSkip(stem) == 0) return;
  HeldLoads held(30000.0);  // released by the test; 30 s only if the frame loop waited for the load
  LostFlight f(stem);       // after held: its loader thread is joined before held goes
  const std::vector<std::string> first_tiles{io::locateTilePath(stem, -2, 1)};
  CHECK(f.loaded() == first_tiles);
  f.source->tileLoader().setBeforeLoadHook(held.hook());
  std::size_t allocations = 0;
  int requested_at = -1, frames_held = 0, reloaded_at = -1, restarted_at = -1, processed = 0;
  std::uint64_t attempts_at_request = 0, attempts_held = 0;
  bool holding = false;
  for (int k = 0; k < 26; ++k) {
    const int frame = 26 - k;
    const bool was_lost = f.source->last().status == TrackStatus::kLost;
    PoseEstimate est;
    const std::size_t before = test::threadAllocationCount();
    REQUIRE(f.frame(k, &est) >= 0);
    if (k > 0) allocations += test::threadAllocationCount() - before;  // frame 26 located: the first is not counted
    ++processed;
    if (const char* notice = f.source->takeNotice()) {
      CHECK(std::string(notice) == "mapfix: tiles reloaded at the lost position");
      reloaded_at = frame;
    }
    if (est.relocalized && restarted_at < 0) restarted_at = frame;
    if (holding) {  // a frame processed while the load is held on the loader thread: the old tiles in use
      ++frames_held;
      attempts_held = f.source->stats().locate_attempts - attempts_at_request;
      CHECK(f.loaded() == first_tiles);
      CHECK(reloaded_at < 0);
    }
    if (!was_lost && f.source->last().status == TrackStatus::kLost && requested_at < 0) {
      requested_at = frame;  // the request is made on this frame; the loader takes it now
      REQUIRE(held.waitEntered(1, 10000.0));
      holding = true;
      attempts_at_request = f.source->stats().locate_attempts;
    }
    if (holding && frame <= 6 && frames_held >= 1) {  // the last covered frame: let the load finish
      held.release();
      holding = false;
      REQUIRE(f.source->tileLoader().waitForLoad(10000.0));  // as a load shorter than a frame period
    }
  }
  MESSAGE("lost (reload requested) at frame " << requested_at << ", " << frames_held << " frames processed with the "
          "load held (" << attempts_held << " localizer attempts on the old tiles), swapped at frame " << reloaded_at
          << ", restarted at frame " << restarted_at << "; " << allocations << " heap allocations after the first frame");
  CHECK(processed == 26);
  CHECK(requested_at >= 7);
  CHECK(requested_at <= 14);
  CHECK(frames_held >= 1);
  CHECK(attempts_held == std::uint64_t(frames_held));  // every held frame was a localizer attempt
  CHECK_FALSE(held.timedOut());
  CHECK(held.entered() == 1);
  CHECK(held.signalsBlocked());  // SIGINT / SIGTERM reach the node's threads, not the loader
  CHECK(reloaded_at == requested_at - frames_held - 1);  // the frame after the load finished
  CHECK(f.loaded() == std::vector<std::string>{io::locateTilePath(stem, -1, 1)});
  CHECK(f.source->stats().starts == 2);
  CHECK(restarted_at >= 1);
  CHECK(restarted_at <= reloaded_at);
  CHECK(allocations == 0);
}

TEST_CASE("pose.db tiles at the first GPS fix: loaded on the loader thread while the frames go on; the localizer "
          "starts on the frame after the swap") {
  TempDir dir;
  const std::string stem = dir.path + "/castle";
  if (castleTilesOrSkip(stem) == 0) return;
  HeldLoads held(30000.0);  // released by the test; 30 s only if the frame loop waited for the load
  CastleNode c(stem);
  c.setOrigin();
  NodeParts parts;  // after held: its loader thread is joined before held goes
  std::string error;
  REQUIRE_MESSAGE(makeNodeParts(c.cfg, &parts, &error), error);
  auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
  REQUIRE(source->autoStart() == nullptr);
  source->tileLoader().setBeforeLoadHook(held.hook());
  io::SimAhrs ahrs(7, 30.0, 0.5, 40.0);
  AutopilotState ap;
  c.setAttitude(&ahrs, parts.frames, 0, c.slot(0, 0).t_capture_ns, &ap);
  c.setGpsFix(c.level(0), c.slot(0, 0).t_capture_ns, &ap);
  PoseEstimate est;
  REQUIRE(source->process(c.slot(0, 0), ap, &est) == 0);  // the fix: the load starts, the frame returns
  CHECK(std::string(source->takeNotice()) == "mapfix: loading the tiles at the first GPS fix");
  REQUIRE(held.waitEntered(1, 10000.0));
  constexpr std::uint64_t kHeldFrames = 5;
  std::uint64_t frames_held = 0;
  for (std::uint64_t k = 1; k <= kHeldFrames; ++k) {  // frames 1-3, where the camera barely moves
    const std::size_t i = std::size_t(k % 3);
    c.setAttitude(&ahrs, parts.frames, i, c.slot(i, k).t_capture_ns, &ap);
    REQUIRE(source->process(c.slot(i, k), ap, &est) == 0);
    CHECK(source->autoStart() == nullptr);
    CHECK(std::string(source->state()) == "tracker: loading the tiles at the first GPS fix");
    CHECK(source->takeNotice() == nullptr);
    frames_held += held.finished() == 0;
  }
  CHECK(frames_held == kHeldFrames);  // every one processed while the load was held
  CHECK(source->stats().locate_attempts == 0);
  held.release();
  REQUIRE(source->tileLoader().waitForLoad(60000.0));
  const std::size_t i = 1;
  c.setAttitude(&ahrs, parts.frames, i, c.slot(i, kHeldFrames + 1).t_capture_ns, &ap);
  REQUIRE(source->process(c.slot(i, kHeldFrames + 1), ap, &est) >= 0);  // swapped in at its start
  REQUIRE(source->autoStart() != nullptr);
  CHECK(std::string(source->takeNotice()) == "mapfix: tiles loaded at the first GPS fix");
  CHECK(source->stats().locate_attempts == 1);  // the localizer started on this frame
  CHECK(holds(source->autoStart()->tiles(), tileOf(c.level(0))));
  CHECK(source->tileLoader().running());  // the same thread serves the reloads
  CHECK(held.entered() == 1);
  CHECK_FALSE(held.timedOut());
  CHECK(held.signalsBlocked());
  REQUIRE(held.positions().size() == 1);
  CHECK(std::abs(held.positions()[0].first - c.level(0).x()) < 0.01);
  CHECK(std::abs(held.positions()[0].second - c.level(0).y()) < 0.01);
}

TEST_CASE("pose.db tiles: a reload whose tile fails its check is reported, the loaded tiles stay in use") {
  TempDir dir;
  const std::string stem = dir.path + "/castle";
  if (castleTilesOrSkip(stem) == 0) return;
  LostFlight f(stem);  // every tile checked at start-up
  const std::string target = io::locateTilePath(stem, -1, 1);
  corruptTile(target);
  const std::vector<std::string> first_tiles = f.loaded();
  std::size_t allocations = 0;
  int failed_at = -1, requested_at = -1;
  for (int k = 0; k < 26; ++k) {
    const bool was_lost = f.source->last().status == TrackStatus::kLost;
    PoseEstimate est;
    const std::size_t before = test::threadAllocationCount();
    REQUIRE(f.frame(k, &est) >= 0);
    if (k > 0) allocations += test::threadAllocationCount() - before;
    if (const char* notice = f.source->takeNotice()) {
      CHECK(std::string(notice) == "mapfix: tile reload failed, old tiles kept");
      CHECK(std::string(notice).size() <= 49);  // one STATUSTEXT (50 characters, terminated)
      const std::string error = f.source->tileLoader().lastError();
      CHECK_MESSAGE(error.find(target) != std::string::npos, error);
      failed_at = 26 - k;
    }
    if (!was_lost && f.source->last().status == TrackStatus::kLost && requested_at < 0) {
      requested_at = 26 - k;
      REQUIRE(f.source->tileLoader().waitForLoad(10000.0));
    }
  }
  CHECK(requested_at > 1);
  CHECK(failed_at == requested_at - 1);
  CHECK(f.loaded() == first_tiles);
  CHECK(f.source->stats().starts == 1);  // the old tile locates none of frames 1-16
  CHECK(f.source->stats().locate_attempts >= std::uint64_t(requested_at - 1));  // frames still went to the localizer
  CHECK(allocations == 0);
}

TEST_CASE("io::TileLoader: one load in flight, a newer request replaces a waiting one; stop joins a load in flight") {
  TempDir dir;
  const std::string stem = dir.path + "/castle";
  if (castleTilesOrSkip(stem) == 0) return;
  HeldLoads held(30000.0), self_released(300.0);  // outlive the loader thread
  LostFlight f(stem);                             // loaded: frame 26's tile, radius 0.01 m
  io::TileLoader& loader = f.source->tileLoader();
  const auto centre = [](std::int32_t n, std::int32_t e) {
    return std::make_pair((n + 0.5) * kTileM, (e + 0.5) * kTileM);
  };
  const auto a = centre(0, 1), c = centre(-1, 1);  // two tiles that are not the loaded one (n-2 e1)
  REQUIRE(::access(io::locateTilePath(stem, 0, 1).c_str(), R_OK) == 0);

  SUBCASE("bounded: A in flight, B replaced by C; C is the next load, B never") {
    loader.setBeforeLoadHook(held.hook());
    loader.request(a.first, a.second);
    REQUIRE(held.waitEntered(1, 10000.0));
    loader.request(0.5 * kTileM, 100.0);  // B: replaced before the loader is free
    loader.request(c.first, c.second);
    CHECK(loader.poll() == io::TileLoader::Poll::kNothing);  // A still in flight
    CHECK(loader.loadsStarted() == 1);
    held.release();
    REQUIRE(loader.waitForLoad(10000.0));
    CHECK(loader.loadsStarted() == 1);  // C waits for A's swap: the spare buffer holds A
    REQUIRE(loader.poll() == io::TileLoader::Poll::kSwapped);
    CHECK(loader.swappedNorthM() == a.first);
    REQUIRE(held.waitEntered(2, 10000.0));
    REQUIRE(loader.waitForLoad(10000.0));
    REQUIRE(loader.poll() == io::TileLoader::Poll::kSwapped);
    CHECK(loader.swappedNorthM() == c.first);
    CHECK(loader.swappedEastM() == c.second);
    CHECK(loader.loadsStarted() == 2);
    CHECK(held.positions() == std::vector<std::pair<double, double>>{a, c});
    CHECK(f.loaded() == std::vector<std::string>{io::locateTilePath(stem, -1, 1)});
    CHECK(loader.poll() == io::TileLoader::Poll::kNothing);
  }
  SUBCASE("shutdown while a load is in flight (SIGINT meanwhile): the node's pose source joins it") {
    loader.setBeforeLoadHook(self_released.hook());  // nobody releases it: it lets the load go after 300 ms
    loader.request(a.first, a.second);
    REQUIRE(self_released.waitEntered(1, 10000.0));
    CHECK(self_released.finished() == 0);
    // SIGINT to the process while the load runs: handled on this thread (the loader blocks signals),
    // at once, not after the load.
    struct sigaction sa {}, previous {};
    sa.sa_handler = onSigint;
    REQUIRE(sigaction(SIGINT, &sa, &previous) == 0);
    ::kill(::getpid(), SIGINT);  // delivered before kill() returns: this thread does not block it
    sigaction(SIGINT, &previous, nullptr);
    CHECK(g_sigint_seen.load());
    CHECK(pthread_equal(g_sigint_thread, pthread_self()) != 0);
    CHECK(self_released.finished() == 0);
    f.parts.poses.reset();  // ~TrackerPoseSource: the loader stops after the load, before the AutoStart goes
    CHECK(self_released.finished() == 1);
    CHECK(self_released.timedOut());
  }
  SUBCASE("shutdown with a finished load never swapped in, and stop() twice") {
    loader.request(a.first, a.second);
    REQUIRE(loader.waitForLoad(10000.0));
    loader.stop();
    CHECK_FALSE(loader.running());
    CHECK(f.loaded() == std::vector<std::string>{io::locateTilePath(stem, -2, 1)});  // never swapped in
    loader.stop();
    f.parts.poses.reset();
  }
}
