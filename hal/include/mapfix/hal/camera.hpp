#pragma once
// One interface for every camera source (V4L2, libcamera, image files, simulator). A source hands
// out frames: a zero-copy view of the luma plane plus the capture time, valid until release().
// open() allocates every buffer; acquire()/release() allocate nothing. Codes: acquire() returns 1
// (a frame), 0 (timeout), -EPIPE (end of a finite sequence), -ENODEV (device gone: close, reopen
// with back-off), or another -errno. Nothing here exits or throws.
#include <cstdint>
#include <memory>
#include <string>

#include "mapfix/base/image_view.hpp"
#include "mapfix/hal/luma.hpp"

namespace mapfix::hal {

struct CameraFrame {
  ConstImageU8 luma;
  std::int64_t t_capture_ns = 0;  // CLOCK_MONOTONIC, start of exposure where the backend knows it
  std::uint64_t sequence = 0;     // counts frames from 0; gaps mean the driver dropped some
  int slot = -1;                  // backend buffer index, for release()
};

struct CameraConfig {
  int width = 640;
  int height = 480;
  PixelFormat format = PixelFormat::kGrey;  // preferred; a source may fall back to another luma format
  int buffers = 4;
  double fps = 30.0;        // files / simulator pacing (0 = as fast as frames are asked for)
  bool loop = false;        // files: start again at the end instead of -EPIPE
  bool preload = false;     // files: decode every frame at open(); acquire() then only hands out views
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual int open(const CameraConfig& config) = 0;
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  virtual int acquire(int timeout_ms, CameraFrame* out) = 0;
  virtual int release(const CameraFrame& frame) = 0;
  virtual const char* backendName() const = 0;
  // What open() negotiated (the device may adjust size and format).
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual PixelFormat format() const = 0;
};

// "v4l2:/dev/video0", "libcamera:ID" (ID empty or a number = index, else a camera id),
// "files:PATTERN" (printf pattern with one integer, e.g. frames/img_%04d.pgm). The simulator is
// created by the app (it needs a scene; see SimCameraSource). -EINVAL for an unknown scheme,
// -ENOTSUP for a backend that was not built in.
int makeCameraSource(const std::string& spec, std::unique_ptr<CameraSource>* out);

// Reopen delays: 100 ms doubling to 5 s; reset() after a success.
class Backoff {
 public:
  explicit Backoff(int first_ms = 100, int max_ms = 5000) : first_ms_(first_ms), max_ms_(max_ms), next_ms_(first_ms) {}
  int nextDelayMs() {
    const int d = next_ms_;
    next_ms_ = next_ms_ >= max_ms_ / 2 ? max_ms_ : next_ms_ * 2;
    return d;
  }
  void reset() { next_ms_ = first_ms_; }

 private:
  int first_ms_, max_ms_, next_ms_;
};

}  // namespace mapfix::hal
