#pragma once
// Image files for the apps and tests: PGM/PPM (through core's allocation-free codec,
// mapfix/imageio/pnm.hpp) and PNG (libpng), plus the conversion to the 8-bit grey image the
// pipeline runs on. Allocates; never used on the frame path.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/base/image_view.hpp"

namespace mapfix::io {

// Samples row-major, channels interleaved (1 grey, 2 grey+alpha, 3 RGB, 4 RGBA), no padding;
// values in [0, maxval] as stored in the file (maxval 255 for 8-bit PNG, 65535 for 16-bit).
struct Image {
  std::int32_t width = 0, height = 0, channels = 0;
  std::uint32_t maxval = 0;
  std::vector<std::uint16_t> samples;

  std::size_t sampleCount() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
           static_cast<std::size_t>(channels);
  }
  std::uint16_t at(int x, int y, int c) const {
    return samples[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                    static_cast<std::size_t>(x)) *
                       static_cast<std::size_t>(channels) +
                   static_cast<std::size_t>(c)];
  }
};

// The pipeline's input: 8-bit grey, stride = width.
struct GreyImage {
  std::int32_t width = 0, height = 0;
  std::vector<std::uint8_t> pixels;

  ImageU8 view() { return ImageU8(pixels.data(), width, height); }
  ConstImageU8 view() const { return ConstImageU8(pixels.data(), width, height); }
};

// Decode by content (PNG signature, else Netpbm magic), not by file name. On failure `error`
// says why ("path: reason").
bool decodeImage(const std::vector<std::uint8_t>& bytes, Image* image, std::string* error);
bool readImage(const std::string& path, Image* image, std::string* error);

// Encoders. PNM: binary P5 (1 channel) or P6 (3 channels), 16-bit when maxval > 255. PNG: 8-bit
// when maxval <= 255 (samples rescaled to 0..255 if maxval < 255), else 16-bit (rescaled to
// 0..65535 if maxval < 65535). writeImage picks by extension: .png, else .pgm/.ppm/.pnm.
bool encodePnmFile(const Image& image, std::vector<std::uint8_t>* bytes, std::string* error);
bool encodePng(const Image& image, std::vector<std::uint8_t>* bytes, std::string* error);
bool writeImage(const std::string& path, const Image& image, std::string* error);

// Luma (ITU-R BT.601 weights 0.299, 0.587, 0.114, as OpenCV's cvtColor uses), alpha ignored,
// rescaled from [0, maxval] to [0, 255] with rounding.
GreyImage toGrey(const Image& image);
bool readGrey(const std::string& path, GreyImage* grey, std::string* error);
// An 8-bit grey view as an Image (maxval 255), to write it.
Image fromGrey(ConstImageU8 grey);

// Whole-file helpers shared by the loaders.
bool readFileBytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error);
bool writeFileBytes(const std::string& path, const std::vector<std::uint8_t>& bytes, std::string* error);

}  // namespace mapfix::io
