#pragma once
// Image sequences as a camera: a printf-style pattern with one integer (img_%04d.pgm), read in
// order from index 0 (or 1 when there is no 0), paced at config.fps. PGM (P5, 8-bit) is read
// here; other formats (PNG) through an ImageFileDecoder the app provides, so hal never depends on
// apps/. Buffers: config.buffers slots of the first image's size, allocated at open(). With
// config.preload every frame is decoded at open() (a replay or benchmark without disk I/O per
// frame; at most kMaxPreloadBytes) and acquire() hands out views of those images without a copy.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/slot_pool.hpp"

namespace mapfix::hal {

class ImageFileDecoder {
 public:
  virtual ~ImageFileDecoder() = default;
  virtual bool handles(const char* path) const = 0;
  // Image size without decoding the pixels; 0 or -errno.
  virtual int size(const char* path, int* width, int* height) = 0;
  // Decodes into dst (the size size() reported), as 8-bit luma; 0 or -errno.
  virtual int decode(const char* path, ImageU8 dst) = 0;
};

// PGM P5 (maxval <= 255, comments allowed). 0; -ENOENT/-EACCES from open; -EINVAL malformed or
// (readPgm) a size other than dst's.
int readPgmSize(const char* path, int* width, int* height);
int readPgm(const char* path, ImageU8 dst);
int writePgm(const char* path, ConstImageU8 image);

// Frame `index` of `pattern` into out; -EINVAL unless the pattern has exactly one %d / %0Nd
// (and otherwise only %%), or the name does not fit.
int formatFrameName(const char* pattern, std::uint64_t index, char* out, std::size_t capacity);

class FilesCamera final : public CameraSource {
 public:
  explicit FilesCamera(std::string pattern, ImageFileDecoder* decoder = nullptr)
      : pattern_(std::move(pattern)), decoder_(decoder) {}
  int open(const CameraConfig& config) override;
  void close() override;
  bool isOpen() const override { return open_; }
  // -EPIPE after the last file (unless config.loop), -EBUSY when every slot is still held.
  int acquire(int timeout_ms, CameraFrame* out) override;
  int release(const CameraFrame& frame) override;
  const char* backendName() const override { return "files"; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  PixelFormat format() const override { return PixelFormat::kGrey; }
  std::uint64_t firstIndex() const { return first_; }
  std::uint64_t preloadedFrames() const { return preloaded_; }
  static constexpr std::size_t kMaxPreloadBytes = std::size_t(1) << 31;

 private:
  int sizeOf(const char* path, int* w, int* h);
  int load(const char* path, ImageU8 dst);
  int preloadAll();
  int acquirePreloaded(std::int64_t t_capture_ns, CameraFrame* out);

  std::string pattern_;
  ImageFileDecoder* decoder_;
  CameraConfig config_;
  bool open_ = false;
  int width_ = 0, height_ = 0;
  std::uint64_t first_ = 0, next_ = 0, sequence_ = 0;
  SlotPool slots_;
  std::vector<std::uint8_t> preload_;
  std::uint64_t preloaded_ = 0;
  char name_[4096] = {};
};

}  // namespace mapfix::hal
