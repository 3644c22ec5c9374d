#pragma once
// V4L2 capture with mmap streaming (VIDIOC_REQBUFS / QBUF / DQBUF / STREAMON, poll()). GREY, NV12
// and YU12 buffers are handed out zero-copy; YUYV luma is extracted into one preallocated buffer
// per driver buffer at acquire() (docs/HAL.md).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/hal/camera.hpp"

namespace mapfix::hal {

class V4l2Camera final : public CameraSource {
 public:
  explicit V4l2Camera(std::string device) : device_(std::move(device)) {}
  ~V4l2Camera() override { close(); }
  // -ENOENT no such device, -EACCES no permission (add the user to group video), -ENOTTY /
  // -ENOTSUP not a streaming capture device or no luma format we read, -errno from the driver.
  int open(const CameraConfig& config) override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  int acquire(int timeout_ms, CameraFrame* out) override;
  int release(const CameraFrame& frame) override;
  const char* backendName() const override { return "v4l2"; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  PixelFormat format() const override { return format_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
    std::vector<std::uint8_t> yuyv_luma;  // only for YUYV
  };
  int negotiateFormat(const CameraConfig& config);
  int mapBuffers(int count);

  std::string device_;
  int fd_ = -1;
  int width_ = 0, height_ = 0, bytes_per_line_ = 0;
  PixelFormat format_ = PixelFormat::kUnknown;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  std::uint64_t sequence_ = 0;
};

}  // namespace mapfix::hal
