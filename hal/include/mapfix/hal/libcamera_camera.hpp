#pragma once
// libcamera capture (Debian's libcamera-dev API): camera manager, configuration validate /
// configure, FrameBufferAllocator, requests. Completed requests arrive on libcamera's thread and
// are handed to the processing thread through a lock-free single-producer ring plus an eventfd,
// so the callback never blocks. The libcamera types stay behind a pointer: users of this header
// need no libcamera includes. Without libcamera at build time open() returns -ENOTSUP.
#include <memory>
#include <string>

#include "mapfix/hal/camera.hpp"

namespace mapfix::hal {

class LibcameraCamera final : public CameraSource {
 public:
  // id: "" or a number = that index in the manager's list, otherwise a libcamera camera id.
  explicit LibcameraCamera(std::string id);
  ~LibcameraCamera() override;
  // -ENODEV no such camera (or none at all), -EINVAL configuration rejected, -ENOTSUP no luma
  // format, -EBUSY camera in use by another process, -errno otherwise.
  int open(const CameraConfig& config) override;
  void close() override;
  bool isOpen() const override;
  // -ENODEV after the camera was unplugged (the node closes and reopens with back-off).
  int acquire(int timeout_ms, CameraFrame* out) override;
  int release(const CameraFrame& frame) override;
  const char* backendName() const override { return "libcamera"; }
  int width() const override;
  int height() const override;
  PixelFormat format() const override;
  // Camera ids the manager sees (empty when none or no libcamera); for --camera help and bring-up.
  static int listCameras(std::string* ids_newline_separated);

  struct Impl;

 private:
  std::string id_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapfix::hal
