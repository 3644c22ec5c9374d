#pragma once
// mapfix-node: capture thread (camera -> ring) and processing thread (ring -> pose source ->
// MAVLink; link service, heartbeat, health), each pinned to its own core; or, with
// threads = 1, both in one loop (the benchmark's comparison).
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>

#include "frame_ring.hpp"
#include "latency.hpp"
#include "link.hpp"
#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/gpio.hpp"
#include "node_config.hpp"
#include "pose_output.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

// Called on the thread that did the work, after each frame (tests read per-thread counters there).
class NodeProbe {
 public:
  virtual ~NodeProbe() = default;
  virtual void captured(std::uint64_t frames_in) { (void)frames_in; }
  virtual void processed(std::uint64_t frames_processed, const PoseEstimate* pose) { (void)frames_processed, (void)pose; }
};

struct NodeCounters {
  std::uint64_t frames_in = 0, dropped = 0, processed = 0, poses = 0, poses_out = 0, no_pose = 0, camera_errors = 0;
  std::uint64_t camera_dropped = 0;  // gaps in the camera's frame sequence: the driver's (or simulator's) drops
  std::uint64_t locate_dropped = 0;  // frames dropped (ring full or camera gap) while a localizer attempt ran
  std::uint64_t slow_locates = 0;    // frames with a localizer attempt that took longer than a frame period
  std::uint8_t reset_counter = 0;
};

class Node {
 public:
  Node(const NodeConfig& config, std::unique_ptr<hal::CameraSource> camera, std::unique_ptr<PoseSource> poses,
       const OutputFrames& frames, std::atomic<bool>* stop);
  ~Node();
  // Runs until *stop, --frames N, or the end of a finite camera sequence; 0 or a process exit code.
  int run();
  void setProbe(NodeProbe* probe) { probe_ = probe; }
  NodeCounters counters() const;
  const LatencyHistogram& latency() const { return latency_; }

 private:
  enum class Capture { kFrame, kNothing, kEnd };
  Capture captureOne();
  bool captureWanted() const { return !stop_->load() && !(cfg_.frames && frames_in_.load() >= cfg_.frames); }
  void captureLoop();
  void singleThreadLoop();
  void serviceLink(std::int64_t now_ns, int wait_ms);
  void processLoop();
  bool openCamera();
  void countSequence(std::uint64_t sequence);
  void countTailDrops();
  void countDrop();
  void publish(const FrameSlot& slot, std::int64_t now_ns);
  void reportLocate(std::int64_t took_ns, std::uint64_t dropped_before);
  void periodic(std::int64_t now_ns);
  void setState(const char* what, int severity);
  void printHealth(std::int64_t now_ns, bool final);

  NodeConfig cfg_;
  std::unique_ptr<hal::CameraSource> camera_;
  std::unique_ptr<PoseSource> poses_;
  std::unique_ptr<hal::Gpio> gpio_;
  std::atomic<bool>* stop_;
  NodeProbe* probe_ = nullptr;
  const char* pose_state_ = nullptr;
  hal::Backoff link_backoff_;
  std::int64_t link_retry_ns_ = 0;
  std::atomic<bool> capture_done_{false};
  FrameRing ring_;
  Link link_;
  OutputFrames frames_;
  AutopilotState autopilot_;
  LatencyHistogram latency_;
  std::FILE* gt_ = nullptr;
  int wake_fd_ = -1;  // eventfd: the capture thread signals a filled slot
  // counters: written by one thread each, read by the health line
  std::atomic<std::uint64_t> frames_in_{0}, dropped_{0}, camera_errors_{0}, camera_reopens_{0};
  std::atomic<std::uint64_t> camera_dropped_{0}, locate_dropped_{0};
  std::atomic<bool> locating_{false};  // the processing thread is in a localizer attempt
  std::uint64_t last_sequence_ = kNoSequence;  // capture thread
  static constexpr std::uint64_t kNoSequence = ~std::uint64_t(0);
  std::uint64_t slow_locates_ = 0;
  std::int64_t next_locate_note_ns_ = 0;
  std::uint64_t processed_ = 0, poses_made_ = 0, poses_out_ = 0, no_pose_ = 0;  // poses: produced; poses_out: sent
  std::uint8_t reset_counter_ = 0;
  bool link_up_ = false;
  std::int64_t next_heartbeat_ns_ = 0, next_health_ns_ = 0, next_pose_state_ns_ = 0, t_start_ns_ = 0;
  char state_[50] = {};
  char pose_text_[50] = {};
};

}  // namespace mapfix::node
