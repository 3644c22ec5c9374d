#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/io/image_file.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using namespace mapfix::io;

namespace {
std::vector<std::uint8_t> bytesOf(const std::string& s) {
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

Image makeImage(int w, int h, int channels, std::uint32_t maxval) {
  Image im;
  im.width = w;
  im.height = h;
  im.channels = channels;
  im.maxval = maxval;
  im.samples.resize(im.sampleCount());
  for (std::size_t i = 0; i < im.samples.size(); ++i)
    im.samples[i] = static_cast<std::uint16_t>((i * 7919u + 13u) % (maxval + 1));
  return im;
}

std::string tempPath(const std::string& name) {
  return "/tmp/mapfix_test_image_" + std::to_string(static_cast<long long>(getpid())) + "_" + name;
}

bool fileExists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }
}  // namespace

TEST_CASE("the ViSP cube frame reads as 640x480 8-bit grey with the file's bytes") {
  const std::string path = mapfix::test::vispData("mbt/cube/image0000.pgm");
  if (!fileExists(path)) {
    MESSAGE("visp-images-data not installed, skipping: " << path);
    return;
  }
  Image image;
  std::string error;
  REQUIRE_MESSAGE(readImage(path, &image, &error), error);
  CHECK(image.width == 640);
  CHECK(image.height == 480);
  CHECK(image.channels == 1);
  CHECK(image.maxval == 255);
  std::vector<std::uint8_t> raw;
  REQUIRE(readFileBytes(path, &raw, &error));
  REQUIRE(raw.size() == 15 + 640 * 480);  // "P5\n640 480\n255\n" then the raster
  bool same = true;
  for (std::size_t i = 0; i < image.samples.size(); ++i) same = same && image.samples[i] == raw[15 + i];
  CHECK(same);
  GreyImage grey = toGrey(image);
  CHECK(grey.view().valid());
  CHECK(grey.pixels[0] == raw[15]);
  CHECK(grey.view().at(639, 479) == raw.back());
  // PNG round trip of the real frame is lossless.
  std::vector<std::uint8_t> png;
  REQUIRE(encodePng(image, &png, &error));
  Image back;
  REQUIRE(decodeImage(png, &back, &error));
  CHECK(back.samples == image.samples);
}

TEST_CASE("ViSP colour files: a PPM and an RGB PNG") {
  const std::string ppm = mapfix::test::vispData("Klimt/Klimt.ppm");
  const std::string png = mapfix::test::vispData("warp/pil_warp_affine_SRT_color_NN.png");
  if (!fileExists(ppm) || !fileExists(png)) {
    MESSAGE("visp-images-data not installed, skipping");
    return;
  }
  Image a, b;
  std::string error;
  REQUIRE_MESSAGE(readImage(ppm, &a, &error), error);
  CHECK(a.channels == 3);
  CHECK(a.maxval == 255);
  REQUIRE_MESSAGE(readImage(png, &b, &error), error);
  CHECK(b.width == 558);
  CHECK(b.height == 560);
  CHECK(b.channels == 3);
  GreyImage grey;
  REQUIRE(readGrey(png, &grey, &error));
  CHECK(grey.width == 558);
  CHECK(grey.pixels.size() == 558u * 560u);
}

TEST_CASE("hand-made PGM/PPM in all four formats decode to the same samples") {
  const char* files[] = {"P2\n2 2\n255\n10 20\n30 40\n", "P5 2 2 255 \x0a\x14\x1e\x28"};
  for (const char* f : files) {
    Image im;
    std::string error;
    REQUIRE_MESSAGE(decodeImage(bytesOf(f), &im, &error), error);
    CHECK(im.samples == std::vector<std::uint16_t>{10, 20, 30, 40});
  }
  Image p3, p6;
  std::string error;
  REQUIRE(decodeImage(bytesOf("P3 1 1 65535 1 2 65535"), &p3, &error));
  REQUIRE(decodeImage(bytesOf(std::string("P6 1 1 65535 \x00\x01\x00\x02\xff\xff", 19)), &p6, &error));
  CHECK(p3.samples == p6.samples);
  CHECK(p6.samples == std::vector<std::uint16_t>{1, 2, 65535});
}

TEST_CASE("PNM and PNG encoders round-trip 8/16-bit grey, grey+alpha, RGB, RGBA") {
  struct Case {
    int channels;
    std::uint32_t maxval;
  };
  const Case cases[] = {{1, 255}, {1, 65535}, {2, 255}, {3, 255}, {3, 65535}, {4, 65535}};
  for (const Case& c : cases) {
    INFO("channels " << c.channels << " maxval " << c.maxval);
    const Image im = makeImage(17, 5, c.channels, c.maxval);
    std::vector<std::uint8_t> bytes;
    std::string error;
    Image back;
    REQUIRE_MESSAGE(encodePng(im, &bytes, &error), error);
    REQUIRE_MESSAGE(decodeImage(bytes, &back, &error), error);
    CHECK(back.channels == c.channels);
    CHECK(back.maxval == c.maxval);
    CHECK(back.samples == im.samples);
    if (c.channels == 1 || c.channels == 3) {
      REQUIRE_MESSAGE(encodePnmFile(im, &bytes, &error), error);
      REQUIRE_MESSAGE(decodeImage(bytes, &back, &error), error);
      CHECK(back.samples == im.samples);
    } else {
      CHECK_FALSE(encodePnmFile(im, &bytes, &error));
    }
  }
}

TEST_CASE("PNG of an odd maxval is rescaled to the full 8-bit range") {
  Image im = makeImage(3, 1, 1, 100);
  im.samples = {0, 50, 100};
  std::vector<std::uint8_t> bytes;
  std::string error;
  REQUIRE(encodePng(im, &bytes, &error));
  Image back;
  REQUIRE(decodeImage(bytes, &back, &error));
  CHECK(back.maxval == 255);
  CHECK(back.samples == std::vector<std::uint16_t>{0, 128, 255});
}

TEST_CASE("malformed PNG and PNM give an error message, never a crash") {
  const Image im = makeImage(40, 30, 3, 255);
  std::vector<std::uint8_t> png;
  std::string error;
  REQUIRE(encodePng(im, &png, &error));
  for (std::size_t cut :
       {std::size_t(8), std::size_t(20), std::size_t(33), png.size() / 2, png.size() - 13}) {
    Image back;
    error.clear();
    const std::vector<std::uint8_t> truncated(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(cut));
    CHECK_FALSE(decodeImage(truncated, &back, &error));
    CHECK(error.rfind("PNG: ", 0) == 0);
  }
  std::vector<std::uint8_t> corrupt = png;
  corrupt[20] ^= 0xff;  // inside IHDR: its CRC no longer matches
  Image back;
  CHECK_FALSE(decodeImage(corrupt, &back, &error));
  CHECK_FALSE(decodeImage(bytesOf("P5 2 2 255 ab"), &back, &error));
  CHECK(error == "PNM: truncated raster");
  CHECK_FALSE(decodeImage(bytesOf("GIF89a"), &back, &error));
}

TEST_CASE("toGrey: BT.601 luma, rescaled from maxval, alpha ignored") {
  Image rgb = makeImage(4, 1, 4, 255);
  rgb.samples = {255, 0, 0, 7, 0, 255, 0, 7, 0, 0, 255, 7, 255, 255, 255, 0};
  const GreyImage g = toGrey(rgb);
  CHECK(g.pixels == std::vector<std::uint8_t>{76, 150, 29, 255});
  Image deep = makeImage(3, 1, 1, 1000);
  deep.samples = {0, 500, 1000};
  CHECK(toGrey(deep).pixels == std::vector<std::uint8_t>{0, 128, 255});
  const Image back = fromGrey(g.view());
  CHECK(back.samples == std::vector<std::uint16_t>{76, 150, 29, 255});
}

TEST_CASE("files: write and read back .png and .pgm; unwritable paths report an error") {
  const Image im = makeImage(9, 4, 1, 255);
  std::string error;
  for (const std::string name : {"a.png", "a.pgm"}) {
    const std::string path = tempPath(name);
    REQUIRE_MESSAGE(writeImage(path, im, &error), error);
    Image back;
    REQUIRE_MESSAGE(readImage(path, &back, &error), error);
    CHECK(back.samples == im.samples);
    std::vector<std::uint8_t> raw;
    REQUIRE(readFileBytes(path, &raw, &error));
    CHECK(raw[0] == (name == "a.png" ? 0x89 : 'P'));
    std::remove(path.c_str());
  }
  CHECK_FALSE(writeImage("/nonexistent-dir/x.png", im, &error));
  CHECK(error.find("/nonexistent-dir/x.png") != std::string::npos);
  Image back;
  CHECK_FALSE(readImage("/nonexistent-dir/x.png", &back, &error));
}
