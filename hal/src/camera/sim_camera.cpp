#include "mapfix/hal/sim_camera.hpp"

#include <errno.h>

#include "mapfix/hal/clock.hpp"

namespace mapfix::hal {

int SimCameraSource::open(const CameraConfig& config) {
  close();
  if (renderer_ == nullptr || config.buffers < 1) return -EINVAL;
  if (renderer_->width() <= 0 || renderer_->height() <= 0) return -EINVAL;
  config_ = config;
  slots_.init(renderer_->width(), renderer_->height(), config.buffers);
  truth_.assign(std::size_t(config.buffers), Pose());
  next_ = 0;
  open_ = true;
  return 0;
}

void SimCameraSource::close() {
  open_ = false;
  slots_.clear();
}

int SimCameraSource::acquire(int timeout_ms, CameraFrame* out) {
  if (!open_) return -EBADF;
  const std::uint64_t count = renderer_->frameCount();
  if (count != 0 && next_ >= count) return -EPIPE;
  if (!slots_.pace(next_, config_.fps, timeout_ms)) return 0;
  const int slot = slots_.take();
  if (slot < 0) return -EBUSY;
  const double t_s = config_.fps > 0 ? double(next_) / config_.fps : double(next_) / 30.0;
  if (const int r = renderer_->render(next_, t_s, slots_.view(slot), &truth_[std::size_t(slot)]); r < 0) {
    (void)slots_.give(slot);
    return r;
  }
  out->luma = slots_.view(slot);
  out->t_capture_ns = monotonicNs();  // after drawing: like a camera's end of readout
  out->sequence = next_++;
  out->slot = slot;
  return 1;
}

int SimCameraSource::release(const CameraFrame& frame) { return slots_.give(frame.slot); }

}  // namespace mapfix::hal
