#include "mapfix/hal/sim_camera.hpp"

#include <errno.h>

#include <algorithm>

namespace mapfix::hal {

int SimCameraSource::open(const CameraConfig& config) {
  close();
  if (renderer_ == nullptr || config.buffers < 1) return -EINVAL;
  if (renderer_->width() <= 0 || renderer_->height() <= 0) return -EINVAL;
  config_ = config;
  slots_.init(renderer_->width(), renderer_->height(), config.buffers);
  truth_.assign(std::size_t(config.buffers), Pose());
  queue_.assign(std::size_t(config.buffers), 0);
  queue_head_ = queue_size_ = 0;
  held_ = 0;
  dropped_ = 0;
  next_ = 0;
  t_open_ns_ = clock_.now_ns();  // the stream starts: frame k is exposed at k / fps from here
  open_ = true;
  return 0;
}

void SimCameraSource::close() {
  open_ = false;
  slots_.clear();
  queue_size_ = 0;
}

std::int64_t SimCameraSource::dueNs(std::uint64_t frame) const {
  return t_open_ns_ + std::int64_t(double(frame) * 1e9 / config_.fps);
}

bool SimCameraSource::flightOver(std::uint64_t frame) const {
  const std::uint64_t count = renderer_->frameCount();
  return count != 0 && frame >= count;
}

// The sensor's frames up to now_ns: into the queue while one of the buffers the application does
// not hold is free, else dropped (a V4L2 driver with no queued buffer, libcamera with no request).
void SimCameraSource::expose(std::int64_t now_ns) {
  const std::size_t depth = std::size_t(std::max(config_.buffers - held_, 0));
  while (!flightOver(next_) && dueNs(next_) <= now_ns) {
    if (queue_size_ < depth) {
      queue_[(queue_head_ + queue_size_) % queue_.size()] = next_;
      ++queue_size_;
    } else {
      ++dropped_;
    }
    ++next_;
  }
}

// The frame acquire() hands out: 1 with *frame, 0 none within timeout_ms, -EPIPE after the flight.
int SimCameraSource::nextFrame(int timeout_ms, std::uint64_t* frame) {
  if (config_.fps <= 0) {
    if (flightOver(next_)) return -EPIPE;
    *frame = next_++;
    return 1;
  }
  std::int64_t now = clock_.now_ns();
  const std::int64_t limit = now + std::int64_t(timeout_ms) * 1000000;
  expose(now);
  // Nothing waiting: sleep until the next exposure (it may be dropped when the application holds
  // every buffer) or the timeout.
  while (queue_size_ == 0) {
    if (flightOver(next_)) return -EPIPE;
    if (now >= limit) return 0;
    clock_.sleep_until_ns(std::min(dueNs(next_), limit));
    now = clock_.now_ns();
    expose(now);
  }
  *frame = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % queue_.size();
  --queue_size_;
  return 1;
}

int SimCameraSource::acquire(int timeout_ms, CameraFrame* out) {
  if (!open_) return -EBADF;
  std::uint64_t frame = 0;
  if (const int r = nextFrame(timeout_ms, &frame); r <= 0) return r;
  const int slot = slots_.take();
  if (slot < 0) return -EBUSY;
  const double t_s = double(frame) / (config_.fps > 0 ? config_.fps : 30.0);
  if (const int r = renderer_->render(frame, t_s, slots_.view(slot), &truth_[std::size_t(slot)]); r < 0) {
    (void)slots_.give(slot);
    return r;
  }
  const std::int64_t drawn_ns = clock_.now_ns();
  out->luma = slots_.view(slot);
  // Paced: the exposure time, as a sensor's driver stamps it (start of frame, jitter-free): the
  // simulator's drawing is its own cost, not the sensor's, and stamping it in gave the tracker's
  // motion model frame intervals that varied with the machine's load. A frame that waited in the
  // queue keeps its early stamp, so the node's latency shows the wait. fps 0: when it was drawn.
  out->t_capture_ns = config_.fps > 0 ? dueNs(frame) : drawn_ns;
  out->sequence = frame;
  out->slot = slot;
  ++held_;
  return 1;
}

int SimCameraSource::release(const CameraFrame& frame) {
  const int r = slots_.give(frame.slot);
  if (r == 0) --held_;
  return r;
}

}  // namespace mapfix::hal
