#include "mapfix/hal/slot_pool.hpp"

#include <errno.h>

#include "mapfix/hal/clock.hpp"

namespace mapfix::hal {

void SlotPool::init(int width, int height, int slots) {
  width_ = width;
  height_ = height;
  pixels_.assign(std::size_t(width) * std::size_t(height) * std::size_t(slots), 0);
  in_use_.assign(std::size_t(slots), false);
  start();
}

void SlotPool::clear() {
  pixels_.clear();
  in_use_.clear();
}

int SlotPool::take() {
  for (std::size_t i = 0; i < in_use_.size(); ++i) {
    if (!in_use_[i]) {
      in_use_[i] = true;
      return int(i);
    }
  }
  return -1;
}

int SlotPool::give(int slot) {
  if (slot < 0 || std::size_t(slot) >= in_use_.size() || !in_use_[std::size_t(slot)]) return -EINVAL;
  in_use_[std::size_t(slot)] = false;
  return 0;
}

ImageU8 SlotPool::view(int slot) {
  return ImageU8(pixels_.data() + std::size_t(slot) * std::size_t(width_) * std::size_t(height_), width_, height_);
}

void SlotPool::start() { t_start_ns_ = monotonicNs(); }

bool SlotPool::pace(std::uint64_t sequence, double fps, int timeout_ms) const {
  if (fps <= 0) return true;
  const std::int64_t due = t_start_ns_ + std::int64_t(double(sequence) * 1e9 / fps);
  const std::int64_t limit = monotonicNs() + std::int64_t(timeout_ms) * 1000000;
  if (due > limit) {
    sleepUntilNs(limit);
    return false;
  }
  sleepUntilNs(due);
  return true;
}

}  // namespace mapfix::hal
