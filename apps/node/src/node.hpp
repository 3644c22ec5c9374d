#pragma once
// mapfix-node: capture thread (camera -> ring) and processing thread (ring -> pose source ->
// MAVLink; link service, heartbeat, health), each pinned to its own core.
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

class Node {
 public:
  Node(const NodeConfig& config, std::unique_ptr<hal::CameraSource> camera, std::unique_ptr<PoseSource> poses,
       std::atomic<bool>* stop);
  ~Node();
  // Runs until *stop, --frames N, or the end of a finite camera sequence; 0 or a process exit code.
  int run();

 private:
  void captureLoop();
  void processLoop();
  bool openCamera();
  void publish(const FrameSlot& slot, std::int64_t now_ns);
  void periodic(std::int64_t now_ns);
  void setState(const char* what, int severity);
  void printHealth(std::int64_t now_ns, bool final);

  NodeConfig cfg_;
  std::unique_ptr<hal::CameraSource> camera_;
  std::unique_ptr<PoseSource> poses_;
  std::unique_ptr<hal::Gpio> gpio_;
  std::atomic<bool>* stop_;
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
  std::uint64_t processed_ = 0, poses_out_ = 0, no_pose_ = 0;
  std::uint8_t reset_counter_ = 0;
  bool link_up_ = false;
  std::int64_t next_heartbeat_ns_ = 0, next_health_ns_ = 0, t_start_ns_ = 0;
  char state_[50] = {};
};

}  // namespace mapfix::node
