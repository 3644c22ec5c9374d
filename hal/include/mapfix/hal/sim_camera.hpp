#pragma once
// The simulator as a camera: a FrameRenderer (the app wires the core rasterizer and a scene into
// it) draws frame k into a preallocated slot, paced at config.fps, and reports the pose it drew
// (ground truth for --gt-out and the HIL test). hal itself knows nothing about scenes.
#include <cstdint>
#include <vector>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/slot_pool.hpp"

namespace mapfix::hal {

class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // false for a renderer without a scene (a test pattern): there is no pose to report then.
  virtual bool hasTruth() const { return true; }
  // Frames the flight has (0 = endless).
  virtual std::uint64_t frameCount() const = 0;
  // Draws frame `index` at simulated time t_s into out; *camera_T_model = the pose drawn. 0 or -errno.
  virtual int render(std::uint64_t index, double t_s, ImageU8 out, Pose* camera_T_model) = 0;
};

class SimCameraSource final : public CameraSource {
 public:
  explicit SimCameraSource(FrameRenderer* renderer) : renderer_(renderer) {}
  int open(const CameraConfig& config) override;
  void close() override;
  bool isOpen() const override { return open_; }
  int acquire(int timeout_ms, CameraFrame* out) override;  // -EPIPE after frameCount()
  int release(const CameraFrame& frame) override;
  const char* backendName() const override { return "sim"; }
  int width() const override { return renderer_->width(); }
  int height() const override { return renderer_->height(); }
  PixelFormat format() const override { return PixelFormat::kGrey; }
  bool hasTruth() const { return renderer_->hasTruth(); }
  // The pose drawn into a frame still held (by slot).
  const Pose& groundTruth(int slot) const { return truth_[std::size_t(slot)]; }

 private:
  FrameRenderer* renderer_;
  CameraConfig config_;
  bool open_ = false;
  SlotPool slots_;
  std::vector<Pose> truth_;
  std::uint64_t next_ = 0;
};

}  // namespace mapfix::hal
