#include "mapfix/hal/v4l2_camera.hpp"

#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstring>

namespace mapfix::hal {

namespace {
int xioctl(int fd, unsigned long request, void* arg) {  // NOLINT: ioctl's request type
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r < 0 ? -errno : 0;
}

std::int64_t stampNs(const timeval& tv) { return std::int64_t(tv.tv_sec) * 1000000000 + std::int64_t(tv.tv_usec) * 1000; }

// The configured format first, then the other luma formats in order of cost (zero-copy first).
constexpr PixelFormat kFallbacks[] = {PixelFormat::kGrey, PixelFormat::kNv12, PixelFormat::kYu12, PixelFormat::kYuyv};
}  // namespace

int V4l2Camera::negotiateFormat(const CameraConfig& config) {
  PixelFormat order[5] = {config.format, kFallbacks[0], kFallbacks[1], kFallbacks[2], kFallbacks[3]};
  for (PixelFormat want : order) {
    if (want == PixelFormat::kUnknown) continue;
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(config.width);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(config.height);
    fmt.fmt.pix.pixelformat = fourccOf(want);
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (const int r = xioctl(fd_, VIDIOC_S_FMT, &fmt); r < 0) {
      if (r == -EINVAL) continue;
      return r;
    }
    // Drivers answer with the nearest format they have; accept it only if it is one we read.
    const PixelFormat got = pixelFormatFromFourcc(fmt.fmt.pix.pixelformat);
    if (got == PixelFormat::kUnknown) continue;
    format_ = got;
    width_ = static_cast<int>(fmt.fmt.pix.width);
    height_ = static_cast<int>(fmt.fmt.pix.height);
    const int min_bpl = minBytesPerLine(got, width_);
    bytes_per_line_ = static_cast<int>(fmt.fmt.pix.bytesperline) >= min_bpl ? int(fmt.fmt.pix.bytesperline) : min_bpl;
    return 0;
  }
  return -ENOTSUP;
}

int V4l2Camera::mapBuffers(int count) {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (const int r = xioctl(fd_, VIDIOC_REQBUFS, &req); r < 0) return r == -EINVAL ? -ENOTSUP : r;
  if (req.count < 2) return -ENOMEM;
  buffers_.resize(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (const int r = xioctl(fd_, VIDIOC_QUERYBUF, &b); r < 0) return r;
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED) return -errno;
    buffers_[i].start = p;
    buffers_[i].length = b.length;
    if (format_ == PixelFormat::kYuyv) buffers_[i].yuyv_luma.resize(std::size_t(width_) * std::size_t(height_));
    if (const int r = xioctl(fd_, VIDIOC_QBUF, &b); r < 0) return r;
  }
  return 0;
}

int V4l2Camera::open(const CameraConfig& config) {
  close();
  fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return -errno;
  v4l2_capability cap{};
  int r = xioctl(fd_, VIDIOC_QUERYCAP, &cap);
  if (r == 0) {
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) r = -ENOTSUP;
  }
  if (r == 0) r = negotiateFormat(config);
  if (r == 0) r = mapBuffers(config.buffers < 2 ? 2 : config.buffers);
  if (r == 0) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    r = xioctl(fd_, VIDIOC_STREAMON, &type);
    streaming_ = r == 0;
  }
  if (r < 0) close();
  sequence_ = 0;
  return r;
}

void V4l2Camera::close() {
  if (fd_ < 0) return;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  for (Buffer& b : buffers_) {
    if (b.start) ::munmap(b.start, b.length);
  }
  buffers_.clear();
  v4l2_requestbuffers req{};  // count 0 frees the driver's buffers
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  (void)xioctl(fd_, VIDIOC_REQBUFS, &req);
  ::close(fd_);
  fd_ = -1;
  streaming_ = false;
}

int V4l2Camera::acquire(int timeout_ms, CameraFrame* out) {
  if (fd_ < 0) return -EBADF;
  pollfd p{fd_, POLLIN, 0};
  const int w = ::poll(&p, 1, timeout_ms);
  if (w < 0) return errno == EINTR ? 0 : -errno;
  if (w == 0) return 0;
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) return -ENODEV;  // unplugged or driver error
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (const int r = xioctl(fd_, VIDIOC_DQBUF, &b); r < 0) return r == -EAGAIN ? 0 : r;
  Buffer& buf = buffers_[b.index];
  int r = 0;
  if (format_ == PixelFormat::kYuyv) {
    ImageU8 dst(buf.yuyv_luma.data(), width_, height_);
    r = extractYuyvLuma(static_cast<const std::uint8_t*>(buf.start), b.bytesused, width_, height_, bytes_per_line_, dst);
    out->luma = dst;
  } else {
    r = lumaView(format_, static_cast<const std::uint8_t*>(buf.start), b.bytesused, width_, height_, bytes_per_line_,
                 &out->luma);
  }
  if (r < 0) {
    (void)xioctl(fd_, VIDIOC_QBUF, &b);  // a short buffer: give it back, report
    return r;
  }
  out->t_capture_ns = stampNs(b.timestamp);
  out->sequence = sequence_++;
  out->slot = static_cast<int>(b.index);
  return 1;
}

int V4l2Camera::release(const CameraFrame& frame) {
  if (fd_ < 0) return -EBADF;
  if (frame.slot < 0 || std::size_t(frame.slot) >= buffers_.size()) return -EINVAL;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = static_cast<std::uint32_t>(frame.slot);
  return xioctl(fd_, VIDIOC_QBUF, &b);
}

}  // namespace mapfix::hal
