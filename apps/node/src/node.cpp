#include "node.hpp"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cstring>
#include <thread>

#include "mapfix/hal/clock.hpp"
#include "mapfix/hal/sim_camera.hpp"

namespace mapfix::node {

namespace {
constexpr std::int64_t kSecondNs = 1000000000;

// Pins the calling thread; a board with fewer cores just runs unpinned (reported once).
void pinTo(int cpu, const char* who) {
  if (cpu < 0) return;
  const long n = sysconf(_SC_NPROCESSORS_ONLN);  // NOLINT: sysconf's type
  if (cpu >= n) {
    std::fprintf(stderr, "mapfix-node: %s thread not pinned (cpu %d, %ld online)\n", who, cpu, n);
    return;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (const int r = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); r != 0)
    std::fprintf(stderr, "mapfix-node: pinning %s thread to cpu %d: %s\n", who, cpu, std::strerror(r));
}

void copyLuma(ConstImageU8 src, ImageU8 dst) {
  for (int y = 0; y < dst.height; ++y) std::memcpy(dst.row(y), src.row(y), std::size_t(dst.width));
}
}  // namespace

Node::Node(const NodeConfig& config, std::unique_ptr<hal::CameraSource> camera, std::unique_ptr<PoseSource> poses,
           const OutputFrames& frames, std::atomic<bool>* stop)
    : cfg_(config),
      camera_(std::move(camera)),
      poses_(std::move(poses)),
      stop_(stop),
      link_(config.sysid, config.compid),
      frames_(frames) {}

NodeCounters Node::counters() const {
  NodeCounters c;
  c.frames_in = frames_in_.load(), c.dropped = dropped_.load(), c.camera_errors = camera_errors_.load();
  c.processed = processed_, c.poses = poses_made_, c.poses_out = poses_out_, c.no_pose = no_pose_, c.reset_counter = reset_counter_;
  c.camera_dropped = camera_dropped_.load(), c.locate_dropped = locate_dropped_.load();
  c.slow_locates = slow_locates_;
  return c;
}

Node::~Node() {
  if (gt_) std::fclose(gt_);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

bool Node::openCamera() {
  hal::Backoff backoff;
  while (!stop_->load()) {
    const int r = camera_->open(cfg_.capture);
    if (r == 0) return true;
    std::fprintf(stderr, "mapfix-node: camera %s: open failed: %s; retrying\n", cfg_.camera.c_str(), std::strerror(-r));
    if (r == -EINVAL || r == -ENOTSUP) return false;  // configuration errors do not heal by waiting
    const int ms = backoff.nextDelayMs();
    for (int t = 0; t < ms && !stop_->load(); t += 50) usleep(50000);
  }
  return false;
}

// A gap in the camera's sequence is frames the driver dropped (no free buffer); a sequence that
// goes back is a reopened camera counting from 0 again.
void Node::countSequence(std::uint64_t sequence) {
  if (last_sequence_ != kNoSequence && sequence > last_sequence_ + 1) {
    const std::uint64_t gap = sequence - last_sequence_ - 1;
    camera_dropped_ += gap;
    if (locating_.load()) locate_dropped_ += gap;
  }
  last_sequence_ = sequence;
}

void Node::countDrop() {
  ++dropped_;
  if (locating_.load()) ++locate_dropped_;
}

// At the end of a simulated flight: the frames after the last delivered one were dropped (the
// application held every buffer), which countSequence() cannot see without a later frame.
void Node::countTailDrops() {
  auto* sim = dynamic_cast<hal::SimCameraSource*>(camera_.get());
  if (sim == nullptr) return;
  const std::uint64_t delivered_to = last_sequence_ == kNoSequence ? 0 : last_sequence_ + 1;
  if (sim->exposed() <= delivered_to) return;
  camera_dropped_ += sim->exposed() - delivered_to;
  last_sequence_ = sim->exposed() - 1;  // counted once, even if the end is reported again
}

Node::Capture Node::captureOne() {
  if (!camera_->isOpen() && !openCamera()) return Capture::kEnd;
  (void)gpio_->trigger();
  hal::CameraFrame frame;
  const int r = camera_->acquire(200, &frame);
  if (r == 0) return Capture::kNothing;
  if (r == -EPIPE) {  // end of a file sequence or flight
    countTailDrops();
    return Capture::kEnd;
  }
  if (r < 0) {
    ++camera_errors_;
    std::fprintf(stderr, "mapfix-node: camera: %s; reopening\n", std::strerror(-r));
    camera_->close();
    last_sequence_ = kNoSequence;
    ++camera_reopens_;
    return Capture::kNothing;
  }
  countSequence(frame.sequence);
  FrameSlot* slot = ring_.beginWrite();
  while (slot == nullptr && !cfg_.drop_when_full && !stop_->load()) {
    usleep(200);  // replays and benchmarks: wait for the processing thread instead of dropping
    slot = ring_.beginWrite();
  }
  Capture result = Capture::kNothing;
  if (slot == nullptr || frame.luma.width != slot->luma.width || frame.luma.height != slot->luma.height) {
    countDrop();
  } else {
    copyLuma(frame.luma, slot->luma);
    slot->t_capture_ns = frame.t_capture_ns;
    // A replay at camera.fps 0 runs faster than it was recorded: the tracker's motion model needs
    // the recording's frame times, the latency figures need the real ones.
    slot->t_frame_ns = cfg_.capture.fps > 0 ? frame.t_capture_ns
                                            : t_start_ns_ + std::int64_t(double(frame.sequence) * 1e9 / cfg_.nominal_fps);
    slot->sequence = frame.sequence;
    auto* sim = dynamic_cast<hal::SimCameraSource*>(camera_.get());
    slot->has_truth = sim != nullptr && sim->hasTruth();
    if (slot->has_truth) slot->camera_T_model_truth = sim->groundTruth(frame.slot);
    ring_.commitWrite();
    ++frames_in_;
    result = Capture::kFrame;
  }
  (void)camera_->release(frame);
  return result;
}

void Node::captureLoop() {
  pinTo(cfg_.capture_cpu, "capture");
  while (captureWanted()) {
    const Capture c = captureOne();
    if (c == Capture::kEnd) break;
    if (c == Capture::kFrame) {
      const std::uint64_t one = 1;
      (void)!::write(wake_fd_, &one, sizeof(one));
      if (probe_) probe_->captured(frames_in_.load());
    }
  }
  capture_done_.store(true);
}

void Node::setState(const char* what, int severity) {
  if (std::strncmp(state_, what, sizeof(state_)) == 0) return;
  std::snprintf(state_, sizeof(state_), "%s", what);
  std::fprintf(stderr, "mapfix-node: state: %s\n", what);
  (void)link_.sendStatusText(std::uint8_t(severity), what);
}

// A localizer attempt longer than a frame period, or frames dropped while it ran: counted, and
// said on the link and the log at most once every 5 s (a long relocalization must not flood them).
void Node::reportLocate(std::int64_t took_ns, std::uint64_t dropped_before) {
  const double period_ms = 1000.0 / (cfg_.capture.fps > 0 ? cfg_.capture.fps : cfg_.nominal_fps);
  const double took_ms = double(took_ns) / 1e6;
  if (took_ms > period_ms) ++slow_locates_;
  const std::uint64_t dropped = locate_dropped_.load();
  const bool news = took_ms > period_ms || dropped != dropped_before;
  if (!news || hal::monotonicNs() < next_locate_note_ns_) return;
  next_locate_note_ns_ = hal::monotonicNs() + 5 * kSecondNs;
  char text[50];  // STATUSTEXT carries 50 characters
  std::snprintf(text, sizeof(text), "mapfix: locate %.0f ms, %llu dropped", took_ms,
                static_cast<unsigned long long>(dropped));  // NOLINT: printf's type
  std::fprintf(stderr, "mapfix-node: %s (frame period %.1f ms; dropped while locating, in all)\n", text,
               period_ms);
  (void)link_.sendStatusText(mav::kSeverityNotice, text);
}

void Node::publish(const FrameSlot& slot, std::int64_t now_ns) {
  PoseEstimate est;
  const bool locating = poses_->locating();
  const std::uint64_t dropped_before = locate_dropped_.load();
  if (locating) locating_.store(true);
  const std::int64_t t0 = hal::monotonicNs();
  const int r = poses_->process(slot, autopilot_, &est);
  if (const char* notice = poses_->takeNotice()) {  // tiles loaded or reloaded: the details went to the log
    std::fprintf(stderr, "mapfix-node: %s\n", notice);
    (void)link_.sendStatusText(mav::kSeverityNotice, notice);
  }
  if (locating) {
    // One thread: the camera's gaps show at the next capture, which clears the flag.
    if (cfg_.threads != 1) locating_.store(false);
    reportLocate(hal::monotonicNs() - t0, dropped_before);
  }
  bool produced = false;
  if (r == 1) {
    if (est.relocalized) ++reset_counter_;
    const auto t_us = std::uint64_t(slot.t_capture_ns / 1000);
    const int w = cfg_.output == OutputMessage::kOdometry
                      ? link_.send(toOdometry(est, frames_, t_us, cfg_.odometry_frame, reset_counter_))
                      : link_.send(toVisionPosition(est, frames_, t_us, reset_counter_));
    produced = true;
    if (w == 0) ++poses_out_;
    ++poses_made_;
  } else {
    ++no_pose_;
  }
  latency_.add(hal::monotonicNs() - slot.t_capture_ns);
  ++processed_;
  if (gt_ && slot.has_truth) {
    const Eigen::Matrix3d& R = slot.camera_T_model_truth.rotation;
    const Eigen::Vector3d& t = slot.camera_T_model_truth.translation;
    std::fprintf(gt_, "%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%lld\n",
                 static_cast<unsigned long long>(slot.sequence), R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1),  // NOLINT
                 R(1, 2), R(2, 0), R(2, 1), R(2, 2), t.x(), t.y(), t.z(),
                 static_cast<long long>(slot.t_capture_ns / 1000));  // NOLINT: the pose messages' time_usec
  }
  (void)now_ns;
  if (probe_) probe_->processed(processed_, produced ? &est : nullptr);
}

void Node::periodic(std::int64_t now_ns) {
  if (now_ns >= next_heartbeat_ns_) {
    (void)link_.sendHeartbeat(mav::kMavStateActive);
    next_heartbeat_ns_ += std::int64_t(double(kSecondNs) / cfg_.heartbeat_hz);
    if (next_heartbeat_ns_ < now_ns) next_heartbeat_ns_ = now_ns;
  }
  const bool up = link_.autopilotAlive(now_ns);
  if (up != link_up_) {
    link_up_ = up;
    setState(up ? "mapfix: autopilot link up" : "mapfix: autopilot link lost", up ? mav::kSeverityInfo : mav::kSeverityWarning);
  }
  // The pose source's state as STATUSTEXT when it changes, at most once a second (a tracker that
  // alternates between tracked and predicted frames must not flood the link), except news that
  // cannot wait (lost, locating).
  if (const char* ps = poses_->state(); ps != pose_state_ && (now_ns >= next_pose_state_ns_ || poses_->stateUrgent())) {
    pose_state_ = ps;
    next_pose_state_ns_ = now_ns + kSecondNs;
    std::snprintf(pose_text_, sizeof(pose_text_), "mapfix: %s", ps);
    std::fprintf(stderr, "mapfix-node: %s\n", pose_text_);
    (void)link_.sendStatusText(mav::kSeverityInfo, pose_text_);
  }
  if (now_ns >= next_health_ns_) {
    printHealth(now_ns, false);
    next_health_ns_ += std::int64_t(double(kSecondNs) / cfg_.health_hz);
  }
}

void Node::printHealth(std::int64_t now_ns, bool final) {
  const LinkStats& ls = link_.stats();
  const mav::ParserStats& ps = link_.parserStats();
  const PoseSourceStats st = poses_->stats();
  std::printf(
      "%s t=%.1fs frames_in=%llu dropped=%llu processed=%llu poses=%llu poses_out=%llu no_pose=%llu pose_source=\"%s\" pose_state=\"%s\" "
      "camera_errors=%llu link=%s tx=%llu tx_err=%llu rx=%llu crc_err=%u timesync=%llu "
      "latency_capture_to_done_ms p50=%.2f p99=%.2f max=%.2f locate=%llu/%llu starts=%llu locate_ms_max=%.1f "
      "reset_counter=%u camera_dropped=%llu locate_dropped=%llu slow_locates=%llu locate_out_of_time=%llu\n",
      final ? "final" : "health", double(now_ns - t_start_ns_) / 1e9,
      static_cast<unsigned long long>(frames_in_.load()), static_cast<unsigned long long>(dropped_.load()),  // NOLINT
      static_cast<unsigned long long>(processed_), static_cast<unsigned long long>(poses_made_),
      static_cast<unsigned long long>(poses_out_),             // NOLINT
      static_cast<unsigned long long>(no_pose_), poses_->name(), poses_->state(),                                           // NOLINT
      static_cast<unsigned long long>(camera_errors_.load()),                                              // NOLINT
      !link_.isOpen() ? "none" : link_up_ ? "up" : "waiting", static_cast<unsigned long long>(ls.tx_frames),  // NOLINT
      static_cast<unsigned long long>(ls.tx_errors), static_cast<unsigned long long>(ls.rx_frames),         // NOLINT
      ps.crc_errors, static_cast<unsigned long long>(ls.timesync_replies), latency_.quantileMs(0.5),        // NOLINT
      latency_.quantileMs(0.99), latency_.maxMs(), static_cast<unsigned long long>(st.located),  // NOLINT
      static_cast<unsigned long long>(st.locate_attempts), static_cast<unsigned long long>(st.starts),  // NOLINT
      st.locate_ms_max, unsigned(reset_counter_),
      static_cast<unsigned long long>(camera_dropped_.load()),  // NOLINT
      static_cast<unsigned long long>(locate_dropped_.load()),  // NOLINT
      static_cast<unsigned long long>(slow_locates_),           // NOLINT
      static_cast<unsigned long long>(st.locate_out_of_time));  // NOLINT
  std::fflush(stdout);
}

void Node::serviceLink(std::int64_t now, int wait_ms) {
  if (!cfg_.uart.empty() && !link_.isOpen() && now >= link_retry_ns_) {
    const int r = link_.open(cfg_.uart, cfg_.baud);
    if (r < 0) {
      std::fprintf(stderr, "mapfix-node: uart %s: %s\n", cfg_.uart.c_str(), std::strerror(-r));
      link_retry_ns_ = now + std::int64_t(link_backoff_.nextDelayMs()) * 1000000;
    } else {
      link_backoff_.reset();
      (void)link_.sendStatusText(mav::kSeverityInfo, state_);  // the state so far, for a fresh link
    }
  }
  if (link_.service(wait_ms, wake_fd_, now, &autopilot_) == -EPIPE) link_.close();
  periodic(hal::monotonicNs());
}

void Node::processLoop() {
  pinTo(cfg_.process_cpu, "process");
  for (;;) {
    const std::int64_t now = hal::monotonicNs();
    if (FrameSlot* slot = ring_.beginRead()) {
      publish(*slot, now);
      ring_.commitRead();
    } else if (capture_done_.load()) {
      break;  // drained
    }
    // With no frame to process, wait for the next one (wake_fd_) or link data, whichever first;
    // 20 ms at most, so heartbeat and health stay on time.
    serviceLink(now, ring_.beginRead() ? 0 : 20);
  }
}

void Node::singleThreadLoop() {
  pinTo(cfg_.process_cpu, "node");
  while (captureWanted()) {
    const Capture c = captureOne();
    locating_.store(false);
    if (c == Capture::kEnd) break;
    const std::int64_t now = hal::monotonicNs();
    if (FrameSlot* slot = ring_.beginRead()) {
      if (probe_) probe_->captured(frames_in_.load());
      publish(*slot, now);
      ring_.commitRead();
    }
    serviceLink(now, 0);
  }
}

int Node::run() {
  hal::GpioConfig gc;
  gc.chip = cfg_.gpio_chip.empty() ? nullptr : cfg_.gpio_chip.c_str();
  gc.trigger_line = cfg_.trigger_line;
  gc.strobe_line = cfg_.strobe_line;
  gc.pulse_us = cfg_.pulse_us;
  if (const int r = hal::openGpio(gc, &gpio_); r < 0) {
    std::fprintf(stderr, "mapfix-node: gpio %s: %s\n", cfg_.gpio_chip.c_str(), std::strerror(-r));
    return 1;
  }
  if (!cfg_.gt_out.empty()) {
    gt_ = std::fopen(cfg_.gt_out.c_str(), "w");
    if (!gt_) return std::fprintf(stderr, "mapfix-node: cannot write %s\n", cfg_.gt_out.c_str()), 1;
    std::fprintf(gt_, "frame,r11,r12,r13,r21,r22,r23,r31,r32,r33,tx,ty,tz,t_us\n");
  }
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) return std::fprintf(stderr, "mapfix-node: eventfd: %s\n", std::strerror(errno)), 1;
  if (!openCamera()) return stop_->load() ? 0 : 1;
  ring_.init(cfg_.ring_slots, camera_->width(), camera_->height());
  t_start_ns_ = next_heartbeat_ns_ = next_health_ns_ = hal::monotonicNs();
  std::fprintf(stderr, "mapfix-node: camera %s (%s %dx%d %s), pose source: %s, uart: %s\n", cfg_.camera.c_str(),
               camera_->backendName(), camera_->width(), camera_->height(), hal::pixelFormatName(camera_->format()),
               poses_->name(), cfg_.uart.empty() ? "none" : cfg_.uart.c_str());
  char state[50];
  std::snprintf(state, sizeof(state), "mapfix: running, %s", poses_->name());
  setState(state, mav::kSeverityInfo);
  if (cfg_.threads == 1) {
    singleThreadLoop();
  } else {
    std::thread capture([this] { captureLoop(); });
    processLoop();
    capture.join();
  }
  (void)link_.sendStatusText(mav::kSeverityNotice, "mapfix: node stopping");
  printHealth(hal::monotonicNs(), true);
  camera_->close();
  return 0;
}

}  // namespace mapfix::node
