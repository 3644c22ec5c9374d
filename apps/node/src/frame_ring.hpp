#pragma once
// The single-producer single-consumer ring between the capture thread and the processing thread:
// `slots` frame buffers allocated once, handed back and forth by index with two atomics. The
// producer never waits: when the consumer is behind, the newest frame is dropped (and counted),
// because a late pose is worth less to the autopilot than a fresh one.
#include <atomic>
#include <cstdint>
#include <vector>

#include "mapfix/base/image_view.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix::node {

struct FrameSlot {
  std::vector<std::uint8_t> pixels;  // width x height, allocated at init
  ImageU8 luma;
  std::int64_t t_capture_ns = 0;  // CLOCK_MONOTONIC: pose time_usec and latency
  std::int64_t t_frame_ns = 0;    // the time the frame shows: t_capture_ns, or nominal in a replay at camera.fps 0
  std::uint64_t sequence = 0;
  bool has_truth = false;
  Pose camera_T_model_truth;  // simulator only
};

class FrameRing {
 public:
  void init(int slots, int width, int height) {
    slots_.resize(std::size_t(slots));
    for (FrameSlot& s : slots_) {
      s.pixels.assign(std::size_t(width) * std::size_t(height), 0);
      s.luma = ImageU8(s.pixels.data(), width, height);
    }
  }
  // Producer: a free slot to fill, or nullptr when the ring is full.
  FrameSlot* beginWrite() {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == slots_.size()) return nullptr;
    return &slots_[h % slots_.size()];
  }
  void commitWrite() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  // Consumer: the oldest filled slot, or nullptr.
  FrameSlot* beginRead() {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[t % slots_.size()];
  }
  void commitRead() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  std::size_t size() const { return slots_.size(); }

 private:
  std::vector<FrameSlot> slots_;
  std::atomic<std::uint32_t> head_{0}, tail_{0};
};

}  // namespace mapfix::node
