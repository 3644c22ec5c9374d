#include "mapfix/hal/files_camera.hpp"

#include <errno.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "mapfix/hal/clock.hpp"

namespace mapfix::hal {

namespace {
// POSIX I/O instead of stdio: fopen() mallocs a FILE per call, and acquire() must not allocate.
struct Fd {
  int fd;
  explicit Fd(const char* path, int flags, int mode = 0) : fd(::open(path, flags | O_CLOEXEC, mode)) {}
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

bool readAll(int fd, std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= std::size_t(r);
  }
  return true;
}

bool writeAll(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t r = ::write(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= std::size_t(r);
  }
  return true;
}

// The header of a PGM is parsed from the first block of the file; `*pixel_offset` is where the
// pixels start. Whitespace and # comments between tokens, exactly one whitespace after maxval.
struct PgmHeader {
  std::uint8_t block[1024];
  std::size_t block_len = 0;
  std::size_t pixel_offset = 0;
  int width = 0, height = 0;
};

int parseToken(const PgmHeader& h, std::size_t* i, int* value) {
  for (;;) {
    while (*i < h.block_len && std::strchr(" \t\r\n", h.block[*i]) != nullptr) ++*i;
    if (*i < h.block_len && h.block[*i] == '#') {
      while (*i < h.block_len && h.block[*i] != '\n') ++*i;
      continue;
    }
    break;
  }
  if (*i >= h.block_len || h.block[*i] < '0' || h.block[*i] > '9') return -EINVAL;
  int v = 0;
  while (*i < h.block_len && h.block[*i] >= '0' && h.block[*i] <= '9') {
    v = v * 10 + (h.block[(*i)++] - '0');
    if (v > 1000000) return -EINVAL;
  }
  *value = v;
  return 0;
}

int readPgmHeader(int fd, PgmHeader* h) {
  const ssize_t n = ::read(fd, h->block, sizeof(h->block));
  if (n < 0) return -errno;
  h->block_len = std::size_t(n);
  if (h->block_len < 2 || h->block[0] != 'P' || h->block[1] != '5') return -EINVAL;
  std::size_t i = 2;
  int maxval = 0;
  if (parseToken(*h, &i, &h->width) < 0 || parseToken(*h, &i, &h->height) < 0 || parseToken(*h, &i, &maxval) < 0)
    return -EINVAL;
  if (i >= h->block_len || h->width <= 0 || h->height <= 0 || maxval <= 0 || maxval > 255) return -EINVAL;
  h->pixel_offset = i + 1;
  return 0;
}

bool endsWith(const char* s, const char* suffix) {
  const std::size_t n = std::strlen(s), m = std::strlen(suffix);
  return n >= m && std::strcmp(s + n - m, suffix) == 0;
}
}  // namespace

int readPgmSize(const char* path, int* width, int* height) {
  Fd file(path, O_RDONLY);
  if (file.fd < 0) return -errno;
  PgmHeader h;
  if (const int r = readPgmHeader(file.fd, &h); r < 0) return r;
  *width = h.width;
  *height = h.height;
  return 0;
}

int readPgm(const char* path, ImageU8 dst) {
  Fd file(path, O_RDONLY);
  if (file.fd < 0) return -errno;
  PgmHeader h;
  if (const int r = readPgmHeader(file.fd, &h); r < 0) return r;
  if (h.width != dst.width || h.height != dst.height || dst.data == nullptr) return -EINVAL;
  std::size_t have = h.block_len - h.pixel_offset;  // pixels already read with the header block
  const std::uint8_t* pending = h.block + h.pixel_offset;
  for (int y = 0; y < h.height; ++y) {
    std::uint8_t* row = dst.row(y);
    const std::size_t from_block = have < std::size_t(h.width) ? have : std::size_t(h.width);
    std::memcpy(row, pending, from_block);
    pending += from_block;
    have -= from_block;
    if (!readAll(file.fd, row + from_block, std::size_t(h.width) - from_block)) return -EINVAL;
  }
  return 0;
}

int writePgm(const char* path, ConstImageU8 image) {
  if (!image.valid()) return -EINVAL;
  Fd file(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (file.fd < 0) return -errno;
  char header[64];
  const int n = std::snprintf(header, sizeof(header), "P5\n%d %d\n255\n", image.width, image.height);
  if (!writeAll(file.fd, reinterpret_cast<const std::uint8_t*>(header), std::size_t(n))) return -EIO;
  for (int y = 0; y < image.height; ++y) {
    if (!writeAll(file.fd, image.row(y), std::size_t(image.width))) return -EIO;
  }
  return 0;
}

int formatFrameName(const char* pattern, std::uint64_t index, char* out, std::size_t capacity) {
  std::size_t o = 0;
  int conversions = 0;
  auto put = [&](char c) {
    if (o + 1 < capacity) out[o] = c;
    ++o;
  };
  for (const char* p = pattern; *p; ++p) {
    if (*p != '%') {
      put(*p);
      continue;
    }
    ++p;
    if (*p == '%') {
      put('%');
      continue;
    }
    int width = 0;
    const bool zero = *p == '0';
    while (*p >= '0' && *p <= '9') width = width * 10 + (*p++ - '0');
    if ((*p != 'd' && *p != 'u') || width > 20 || ++conversions > 1) return -EINVAL;
    char digits[24];
    int n = std::snprintf(digits, sizeof(digits), "%llu", static_cast<unsigned long long>(index));  // NOLINT
    for (int i = n; i < width; ++i) put(zero ? '0' : ' ');
    for (int i = 0; i < n; ++i) put(digits[i]);
  }
  if (conversions != 1 || o + 1 > capacity) return -EINVAL;
  out[o] = '\0';
  return 0;
}

int FilesCamera::sizeOf(const char* path, int* w, int* h) {
  if (decoder_ && decoder_->handles(path)) return decoder_->size(path, w, h);
  if (endsWith(path, ".pgm") || endsWith(path, ".PGM")) return readPgmSize(path, w, h);
  return -ENOTSUP;
}

int FilesCamera::load(const char* path, ImageU8 dst) {
  if (decoder_ && decoder_->handles(path)) return decoder_->decode(path, dst);
  if (endsWith(path, ".pgm") || endsWith(path, ".PGM")) return readPgm(path, dst);
  return -ENOTSUP;
}

int FilesCamera::open(const CameraConfig& config) {
  close();
  config_ = config;
  if (config.buffers < 1) return -EINVAL;
  int r = -ENOENT;
  for (first_ = 0; first_ < 2; ++first_) {
    if (const int f = formatFrameName(pattern_.c_str(), first_, name_, sizeof(name_)); f < 0) return f;
    r = sizeOf(name_, &width_, &height_);
    if (r != -ENOENT) break;
  }
  if (r < 0) return r;
  next_ = first_;
  sequence_ = 0;
  if (config.preload) {
    if (const int p = preloadAll(); p < 0) return p;
    slots_.start();  // pacing starts after the decoding
  } else {
    slots_.init(width_, height_, config.buffers);
  }
  open_ = true;
  return 0;
}

int FilesCamera::preloadAll() {
  const std::size_t frame_bytes = std::size_t(width_) * std::size_t(height_);
  for (std::uint64_t i = first_;; ++i) {
    if (formatFrameName(pattern_.c_str(), i, name_, sizeof(name_)) < 0) return -EINVAL;
    if (::access(name_, R_OK) != 0) break;
    if (preload_.size() + frame_bytes > kMaxPreloadBytes) return -ENOMEM;
    preload_.resize(preload_.size() + frame_bytes);
    ImageU8 dst(preload_.data() + preload_.size() - frame_bytes, width_, height_);
    if (const int r = load(name_, dst); r < 0) return r;
  }
  preloaded_ = preload_.size() / frame_bytes;
  return 0;
}

void FilesCamera::close() {
  open_ = false;
  slots_.clear();
  preload_.clear();
  preload_.shrink_to_fit();
  preloaded_ = 0;
}

int FilesCamera::acquirePreloaded(std::int64_t t_capture_ns, CameraFrame* out) {
  std::uint64_t k = next_ - first_;
  if (k >= preloaded_) {
    if (!config_.loop) return -EPIPE;
    next_ = first_;
    k = 0;
  }
  out->luma = ConstImageU8(preload_.data() + k * std::size_t(width_) * std::size_t(height_), width_, height_);
  out->t_capture_ns = t_capture_ns;
  out->sequence = sequence_++;
  out->slot = -1;  // nothing to give back
  ++next_;
  return 1;
}

int FilesCamera::acquire(int timeout_ms, CameraFrame* out) {
  if (!open_) return -EBADF;
  if (!slots_.pace(sequence_, config_.fps, timeout_ms)) return 0;
  // The frame is "captured" when it is due, before it is read: a read that takes milliseconds (an
  // SD card, a PNG decode) stamped after it moved a streamed frame's time (the node's tracker
  // predicts over it at camera.fps > 0) where a preloaded one's did not move.
  const std::int64_t t_capture_ns = monotonicNs();
  if (config_.preload) return acquirePreloaded(t_capture_ns, out);
  if (formatFrameName(pattern_.c_str(), next_, name_, sizeof(name_)) < 0) return -EINVAL;
  const int slot = slots_.take();
  if (slot < 0) return -EBUSY;
  ImageU8 dst = slots_.view(slot);
  int r = load(name_, dst);
  if (r == -ENOENT && config_.loop && next_ != first_) {
    next_ = first_;
    if (formatFrameName(pattern_.c_str(), next_, name_, sizeof(name_)) == 0) r = load(name_, dst);
  }
  if (r < 0) {
    (void)slots_.give(slot);
    return r == -ENOENT ? -EPIPE : r;  // a missing next file ends the sequence
  }
  out->luma = dst;
  out->t_capture_ns = t_capture_ns;
  out->sequence = sequence_++;
  out->slot = slot;
  ++next_;
  return 1;
}

int FilesCamera::release(const CameraFrame& frame) { return config_.preload ? 0 : slots_.give(frame.slot); }

}  // namespace mapfix::hal
