#pragma once
// The simulator as a camera: a FrameRenderer (the app wires the core rasterizer and a scene into
// it) draws frame k into a preallocated slot, paced at config.fps, and reports the pose it drew
// (ground truth for --gt-out and the HIL test). hal itself knows nothing about scenes.
#include <cstdint>
#include <vector>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/clock.hpp"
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

// Paced at config.fps, it behaves like a V4L2 / libcamera stream with config.buffers buffers:
// the sensor exposes frame k at k / fps from open() whether or not anyone asks; an exposed frame
// waits in a FIFO of the buffers the application does not hold, and a frame exposed while that
// FIFO is full is dropped (a gap in CameraFrame::sequence, counted by dropped()). acquire() hands
// out the oldest waiting frame. So after a slow render (or a slow consumer) the late frames are
// not delivered back to back as if the camera had waited: at most the queue's depth of them come
// late, the rest are gone. Frames are drawn when handed out (frame k's pixels depend only on k);
// the capture stamp is frame k's exposure time (as a driver stamps a sensor's frames: not the
// simulator's drawing time, which varies with the load), so a frame that waited in the queue
// shows its wait in the latency. fps 0: every acquire() draws
// the next frame, nothing is dropped (replays and benchmarks).
// The simulator camera's time source, replaceable for deterministic tests (default: hal's clock).
struct SimClock {
  std::int64_t (*now_ns)() = monotonicNs;
  void (*sleep_until_ns)(std::int64_t) = sleepUntilNs;
};

class SimCameraSource final : public CameraSource {
 public:
  explicit SimCameraSource(FrameRenderer* renderer, SimClock clock = SimClock())
      : renderer_(renderer), clock_(clock) {}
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
  // Frames the stream dropped since open() (no free buffer when they were exposed).
  std::uint64_t dropped() const { return dropped_; }
  // Frames exposed since open(), delivered or dropped: at the end of the flight, the frames after
  // the last delivered one were dropped, and no later sequence number shows that gap.
  std::uint64_t exposed() const { return next_; }

 private:
  std::int64_t dueNs(std::uint64_t frame) const;
  bool flightOver(std::uint64_t frame) const;
  void expose(std::int64_t now_ns);
  int nextFrame(int timeout_ms, std::uint64_t* frame);

  FrameRenderer* renderer_;
  SimClock clock_;
  CameraConfig config_;
  bool open_ = false;
  SlotPool slots_;
  std::vector<Pose> truth_;
  std::uint64_t next_ = 0;  // fps 0: the next frame to draw; paced: the next frame the sensor exposes
  // Paced: frames exposed and waiting for acquire(), oldest first (a ring of config.buffers).
  std::vector<std::uint64_t> queue_;
  std::size_t queue_head_ = 0, queue_size_ = 0;
  int held_ = 0;  // frames handed out and not released
  std::int64_t t_open_ns_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace mapfix::hal
