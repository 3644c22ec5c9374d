#pragma once
// Preallocated luma slots and camera-like pacing, shared by the sources that make their own
// pixels (files, simulator): open() sizes everything, acquire()/release() never allocate.
#include <cstdint>
#include <vector>

#include "mapfix/base/image_view.hpp"

namespace mapfix::hal {

class SlotPool {
 public:
  void init(int width, int height, int slots);
  void clear();
  int slots() const { return int(in_use_.size()); }
  // A free slot (marked in use) or -1.
  int take();
  // 0, or -EINVAL for a slot that is not held.
  int give(int slot);
  ImageU8 view(int slot);
  // Sleeps until frame `sequence` is due at `fps` since start(), but at most timeout_ms; true when
  // it is due (false: timed out first). fps <= 0: always due.
  void start();
  bool pace(std::uint64_t sequence, double fps, int timeout_ms) const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> pixels_;
  std::vector<bool> in_use_;
  std::int64_t t_start_ns_ = 0;
};

}  // namespace mapfix::hal
