#include <errno.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/clock.hpp"
#include "mapfix/hal/files_camera.hpp"
#include "mapfix/hal/libcamera_camera.hpp"
#include "mapfix/hal/luma.hpp"
#include "mapfix/hal/sim_camera.hpp"
#include "mapfix/hal/v4l2_camera.hpp"
#include "mapfix_test.hpp"
#include "temp_dir.hpp"

using namespace mapfix;
using namespace mapfix::hal;

namespace {
using mapfix::test::TempDir;

std::vector<std::uint8_t> pattern(int w, int h, int seed) {
  std::vector<std::uint8_t> p(std::size_t(w * h));
  for (int i = 0; i < w * h; ++i) p[std::size_t(i)] = std::uint8_t((i * 7 + seed * 31) & 0xFF);
  return p;
}
}  // namespace

TEST_CASE("luma.cpp's numeric errno values are the real ones") {
  CHECK(EINVAL == 22);
  CHECK(ENOTSUP == 95);
}

TEST_CASE("fourcc and names") {
  for (PixelFormat f : {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kNv12, PixelFormat::kYu12}) {
    CHECK(pixelFormatFromFourcc(fourccOf(f)) == f);
    CHECK(pixelFormatFromName(pixelFormatName(f)) == f);
  }
  CHECK(fourccOf(PixelFormat::kYuyv) == 0x56595559u);  // V4L2_PIX_FMT_YUYV
  CHECK(pixelFormatFromName("I420") == PixelFormat::kYu12);
  CHECK(pixelFormatFromName("MJPG") == PixelFormat::kUnknown);
  CHECK(pixelFormatFromFourcc(fourcc('M', 'J', 'P', 'G')) == PixelFormat::kUnknown);
}

TEST_CASE("GREY / NV12 / YU12: the luma view points into the buffer, with the driver's stride") {
  const int w = 6, h = 4, bpl = 8;
  std::vector<std::uint8_t> buf(frameBytes(PixelFormat::kNv12, w, h, bpl));
  CHECK(buf.size() == std::size_t(bpl * h * 3 / 2));
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = std::uint8_t(i);
  for (PixelFormat f : {PixelFormat::kGrey, PixelFormat::kNv12, PixelFormat::kYu12}) {
    ConstImageU8 v;
    REQUIRE(lumaView(f, buf.data(), buf.size(), w, h, bpl, &v) == 0);
    CHECK(v.data == buf.data());
    CHECK(v.stride == bpl);
    CHECK(v.at(5, 3) == buf[3 * bpl + 5]);
  }
  ConstImageU8 v;
  CHECK(lumaView(PixelFormat::kGrey, buf.data(), std::size_t(bpl * (h - 1) + w - 1), w, h, bpl, &v) == -EINVAL);
  CHECK(lumaView(PixelFormat::kGrey, buf.data(), buf.size(), w, h, w - 1, &v) == -EINVAL);
  CHECK(lumaView(PixelFormat::kYuyv, buf.data(), buf.size(), w, h, 2 * w, &v) == -ENOTSUP);
  CHECK(lumaView(PixelFormat::kUnknown, buf.data(), buf.size(), w, h, w, &v) == -ENOTSUP);
}

TEST_CASE("YUYV: the Y samples are every other byte, per padded line") {
  const int w = 4, h = 2, bpl = 10;
  std::vector<std::uint8_t> yuyv(std::size_t(bpl * h), 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) yuyv[std::size_t(y * bpl + 2 * x)] = std::uint8_t(10 * y + x);
  std::uint8_t out[w * h];
  REQUIRE(extractYuyvLuma(yuyv.data(), yuyv.size(), w, h, bpl, ImageU8(out, w, h)) == 0);
  CHECK(out[0] == 0);
  CHECK(out[3] == 3);
  CHECK(out[4] == 10);
  CHECK(out[7] == 13);
  CHECK(extractYuyvLuma(yuyv.data(), std::size_t(bpl * (h - 1) + 2 * w - 1), w, h, bpl, ImageU8(out, w, h)) == -EINVAL);
  CHECK(extractYuyvLuma(yuyv.data(), yuyv.size(), w, h, bpl, ImageU8(out, w - 1, h)) == -EINVAL);
}

TEST_CASE("frame name patterns") {
  char name[64];
  REQUIRE(formatFrameName("dir/img_%04d.pgm", 7, name, sizeof(name)) == 0);
  CHECK(std::string(name) == "dir/img_0007.pgm");
  REQUIRE(formatFrameName("100%%_%d.pgm", 12345, name, sizeof(name)) == 0);
  CHECK(std::string(name) == "100%_12345.pgm");
  CHECK(formatFrameName("img.pgm", 1, name, sizeof(name)) == -EINVAL);
  CHECK(formatFrameName("%d_%d.pgm", 1, name, sizeof(name)) == -EINVAL);
  CHECK(formatFrameName("%s.pgm", 1, name, sizeof(name)) == -EINVAL);
  CHECK(formatFrameName("a_long_name_%08d.pgm", 1, name, 8) == -EINVAL);
}

TEST_CASE("PGM read/write and its errors") {
  TempDir dir;
  const auto px = pattern(13, 5, 1);
  const std::string p = dir.path + "/a.pgm";
  REQUIRE(writePgm(p.c_str(), ConstImageU8(px.data(), 13, 5)) == 0);
  int w = 0, h = 0;
  REQUIRE(readPgmSize(p.c_str(), &w, &h) == 0);
  CHECK(w == 13);
  CHECK(h == 5);
  std::vector<std::uint8_t> back(px.size());
  REQUIRE(readPgm(p.c_str(), ImageU8(back.data(), 13, 5)) == 0);
  CHECK(back == px);
  CHECK(readPgm(p.c_str(), ImageU8(back.data(), 5, 13)) == -EINVAL);
  CHECK(readPgmSize((dir.path + "/missing.pgm").c_str(), &w, &h) == -ENOENT);
  const std::string bad = dir.path + "/bad.pgm";
  std::FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("P5\n# a comment\n4 4\n65535\n", f);  // 16-bit PGM: not ours
  std::fclose(f);
  CHECK(readPgmSize(bad.c_str(), &w, &h) == -EINVAL);
  f = std::fopen(bad.c_str(), "w");
  std::fputs("P5 4 4 255\nshort", f);  // truncated pixels
  std::fclose(f);
  REQUIRE(readPgmSize(bad.c_str(), &w, &h) == 0);
  std::uint8_t small[16];
  CHECK(readPgm(bad.c_str(), ImageU8(small, 4, 4)) == -EINVAL);
}

TEST_CASE("files camera: a sequence from index 1, zero allocations per frame, end, loop, busy") {
  TempDir dir;
  char name[256];
  for (int i = 1; i <= 5; ++i) {
    const auto px = pattern(64, 48, i);
    REQUIRE(formatFrameName((dir.path + "/f_%03d.pgm").c_str(), std::uint64_t(i), name, sizeof(name)) == 0);
    REQUIRE(writePgm(name, ConstImageU8(px.data(), 64, 48)) == 0);
  }
  std::unique_ptr<CameraSource> cam;
  REQUIRE(makeCameraSource("files:" + dir.path + "/f_%03d.pgm", &cam) == 0);
  CameraConfig cfg;
  cfg.fps = 0;
  cfg.buffers = 2;
  REQUIRE(cam->open(cfg) == 0);
  CHECK(cam->width() == 64);
  CHECK(cam->height() == 48);
  int frames = 0, good = 0;
  std::size_t allocs = 0;
  {
    test::AllocationScope scope;
    CameraFrame f;
    while (cam->acquire(100, &f) == 1) {
      const std::uint8_t expected = std::uint8_t(((9 * 64 + 17) * 7 + (frames + 1) * 31) & 0xFF);  // pattern()
      if (f.luma.at(17, 9) == expected && f.sequence == std::uint64_t(frames)) ++good;
      ++frames;
      (void)cam->release(f);
    }
    allocs = scope.count();
  }
  CHECK(frames == 5);
  CHECK(good == 5);
  CHECK(allocs == 0);
  CameraFrame f;
  CHECK(cam->acquire(10, &f) == -EPIPE);

  cfg.loop = true;
  REQUIRE(cam->open(cfg) == 0);
  CameraFrame a, b, c;
  for (int i = 0; i < 5; ++i) {
    REQUIRE(cam->acquire(10, &a) == 1);
    REQUIRE(cam->release(a) == 0);
  }
  REQUIRE(cam->acquire(10, &a) == 1);  // wrapped around to the first file
  CHECK(a.luma.at(17, 9) == pattern(64, 48, 1)[9 * 64 + 17]);
  REQUIRE(cam->acquire(10, &b) == 1);
  CHECK(cam->acquire(10, &c) == -EBUSY);  // both slots held
  CHECK(cam->release(a) == 0);
  CHECK(cam->release(a) == -EINVAL);  // twice
}

TEST_CASE("files camera, preloaded: every frame decoded at open, views without copies or allocation") {
  TempDir dir;
  char name[256];
  for (int i = 1; i <= 4; ++i) {
    const auto px = pattern(32, 16, i);
    REQUIRE(formatFrameName((dir.path + "/g_%02d.pgm").c_str(), std::uint64_t(i), name, sizeof(name)) == 0);
    REQUIRE(writePgm(name, ConstImageU8(px.data(), 32, 16)) == 0);
  }
  FilesCamera cam(dir.path + "/g_%02d.pgm");
  CameraConfig cfg;
  cfg.fps = 0;
  cfg.preload = true;
  REQUIRE(cam.open(cfg) == 0);
  CHECK(cam.preloadedFrames() == 4);
  // The files may go away: nothing is read from the disk after open().
  (void)!std::system(("rm -f '" + dir.path + "'/g_*.pgm").c_str());
  int good = 0;
  std::size_t allocs = 0;
  const std::uint8_t* first_view = nullptr;
  std::uint8_t expected[4];
  for (int k = 0; k < 4; ++k) expected[k] = pattern(32, 16, k + 1)[3 * 32 + 5];
  CameraFrame f;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 4; ++k) {
      if (cam.acquire(10, &f) != 1) break;
      if (k == 0) first_view = f.luma.data;
      good += f.luma.at(5, 3) == expected[k] && f.sequence == std::uint64_t(k);
      (void)cam.release(f);
    }
    allocs = scope.count();
  }
  CHECK(good == 4);
  CHECK(allocs == 0);
  CHECK(cam.acquire(10, &f) == -EPIPE);
  cfg.loop = true;
  REQUIRE(cam.open(cfg) == -ENOENT);  // the files are gone: a reopen reads them again
  cam.close();
  CHECK(cam.preloadedFrames() == 0);
  CHECK(first_view != nullptr);
}

TEST_CASE("files camera paces at the configured rate") {
  TempDir dir;
  const auto px = pattern(8, 8, 0);
  for (int i = 0; i < 4; ++i)
    REQUIRE(writePgm((dir.path + "/p" + std::to_string(i) + ".pgm").c_str(), ConstImageU8(px.data(), 8, 8)) == 0);
  FilesCamera cam(dir.path + "/p%d.pgm");
  CameraConfig cfg;
  cfg.fps = 50;
  // The frames are due from the stream start inside open(), so the clock starts before it: a slow
  // open (qemu, a loaded machine) must not count as frames delivered early.
  const std::int64_t t0 = monotonicNs();
  REQUIRE(cam.open(cfg) == 0);
  CHECK(cam.firstIndex() == 0);
  CameraFrame f;
  for (int i = 0; i < 4; ++i) {
    REQUIRE(cam.acquire(1000, &f) == 1);
    REQUIRE(cam.release(f) == 0);
  }
  const double ms = double(monotonicNs() - t0) / 1e6;
  CHECK(ms >= 59.0);  // frames 0..3 due at 0, 20, 40, 60 ms
  CHECK(ms < 500.0);
  CHECK(cam.acquire(1000, &f) == -EPIPE);
}

namespace {
// A decoder as slow as a frame read from an SD card or a PNG decode on the board: 30 ms a frame.
class SlowDecoder final : public ImageFileDecoder {
 public:
  static constexpr int kDecodeMs = 30;
  bool handles(const char* path) const override {
    return std::string(path).find(".slow") != std::string::npos;
  }
  int size(const char*, int* width, int* height) override { return *width = 8, *height = 8, 0; }
  int decode(const char*, ImageU8 dst) override {
    ::usleep(kDecodeMs * 1000);
    for (int y = 0; y < dst.height; ++y)
      for (int x = 0; x < dst.width; ++x) dst.row(y)[x] = std::uint8_t(x + y);
    return 0;
  }
};
}  // namespace

TEST_CASE("files camera: a frame is stamped when it is due, before a slow read, streamed as preloaded") {
  TempDir dir;
  for (int i = 0; i < 4; ++i) std::ofstream(dir.path + "/s" + std::to_string(i) + ".slow") << "frame";
  SlowDecoder decoder;
  for (const bool preload : {false, true}) {
    INFO("preload " << preload);
    FilesCamera cam(dir.path + "/s%d.slow", &decoder);
    CameraConfig cfg;
    cfg.fps = 0;
    cfg.preload = preload;
    REQUIRE(cam.open(cfg) == 0);
    int early = 0;  // streamed frames stamped in the first half of their acquire() call
    for (int i = 0; i < 4; ++i) {
      CameraFrame f;
      const std::int64_t before = monotonicNs();
      REQUIRE(cam.acquire(1000, &f) == 1);
      const std::int64_t after = monotonicNs();
      REQUIRE(cam.release(f) == 0);
      CHECK(f.t_capture_ns >= before);
      CHECK(f.t_capture_ns <= after);
      // Streamed, the call reads the frame (30 ms). Stamped after the read, the stamp sat at the
      // call's end, 30 ms after the frame was due, where a preloaded frame's did not.
      if (!preload) {
        CHECK(after - before >= SlowDecoder::kDecodeMs * 1000000LL);
        early += f.t_capture_ns - before <= after - f.t_capture_ns ? 1 : 0;
      }
    }
    if (!preload) CHECK(early >= 3);  // one may lose the processor between the call and the stamp
  }
}

TEST_CASE("files camera errors") {
  FilesCamera none("/nonexistent/dir/img_%04d.pgm");
  CHECK(none.open(CameraConfig{}) == -ENOENT);
  FilesCamera bad_pattern("/tmp/img.pgm");
  CHECK(bad_pattern.open(CameraConfig{}) == -EINVAL);
  std::unique_ptr<CameraSource> cam;
  CHECK(makeCameraSource("files:img_%s.pgm", &cam) == -EINVAL);
  CHECK(makeCameraSource("webcam:0", &cam) == -EINVAL);
  CHECK(makeCameraSource("v4l2:", &cam) == -EINVAL);
  CHECK(makeCameraSource("nocolon", &cam) == -EINVAL);
}

TEST_CASE("V4L2: missing device and non-video files are clear errors") {
  V4l2Camera missing("/dev/video-mapfix-none");
  CHECK(missing.open(CameraConfig{}) == -ENOENT);
  CHECK(!missing.isOpen());
  CameraFrame f;
  CHECK(missing.acquire(0, &f) == -EBADF);
  V4l2Camera not_video("/dev/null");
  CHECK(not_video.open(CameraConfig{}) == -ENOTTY);  // VIDIOC_QUERYCAP on a non-V4L2 node
  CHECK(!not_video.isOpen());
}

TEST_CASE("libcamera: without cameras open() is -ENODEV, never a crash") {
  std::string ids;
  const int n = LibcameraCamera::listCameras(&ids);
#if MAPFIX_HAVE_LIBCAMERA
  REQUIRE(n >= 0);
  LibcameraCamera by_id("/base/no/such/camera@0");
  CHECK(by_id.open(CameraConfig{}) == -ENODEV);
  LibcameraCamera past_end(std::to_string(n));
  CHECK(past_end.open(CameraConfig{}) == -ENODEV);
  CameraFrame f;
  CHECK(past_end.acquire(0, &f) == -EBADF);
  if (n == 0) {
    LibcameraCamera first("");
    CHECK(first.open(CameraConfig{}) == -ENODEV);
  }
#else
  CHECK(n == -ENOTSUP);
#endif
}

TEST_CASE("reopen back-off doubles to a cap and resets") {
  Backoff b(100, 1000);
  CHECK(b.nextDelayMs() == 100);
  CHECK(b.nextDelayMs() == 200);
  CHECK(b.nextDelayMs() == 400);
  CHECK(b.nextDelayMs() == 800);
  CHECK(b.nextDelayMs() == 1000);
  CHECK(b.nextDelayMs() == 1000);
  b.reset();
  CHECK(b.nextDelayMs() == 100);
}

namespace {
class GradientRenderer : public FrameRenderer {
 public:
  int width() const override { return 32; }
  int height() const override { return 16; }
  std::uint64_t frameCount() const override { return 3; }
  int render(std::uint64_t index, double t_s, ImageU8 out, Pose* camera_T_model) override {
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) out.at(x, y) = std::uint8_t(x + int(index));
    *camera_T_model = Pose();
    camera_T_model->translation = Eigen::Vector3d(t_s, 0, 0);
    return 0;
  }
};
}  // namespace

TEST_CASE("simulator source: renderer frames, ground truth per slot, end of flight") {
  GradientRenderer r;
  SimCameraSource cam(&r);
  CameraConfig cfg;
  cfg.fps = 100;
  REQUIRE(cam.open(cfg) == 0);
  CameraFrame f;
  for (int i = 0; i < 3; ++i) {
    REQUIRE(cam.acquire(1000, &f) == 1);
    CHECK(f.luma.at(5, 3) == 5 + i);
    CHECK(cam.groundTruth(f.slot).translation.x() == doctest::Approx(i / 100.0));
    REQUIRE(cam.release(f) == 0);
  }
  CHECK(cam.acquire(10, &f) == -EPIPE);
  SimCameraSource no_renderer(nullptr);
  CHECK(no_renderer.open(cfg) == -EINVAL);
}
