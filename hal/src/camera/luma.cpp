#include "mapfix/hal/luma.hpp"

#include <cstring>

namespace mapfix::hal {

namespace {
constexpr int kEinval = 22;   // errno values, kept numeric so this file stays free of OS headers
constexpr int kEnotsup = 95;  // (checked against errno.h in the tests)

struct FormatName {
  PixelFormat format;
  const char* name;
};
constexpr FormatName kNames[] = {
    {PixelFormat::kGrey, "GREY"}, {PixelFormat::kGrey, "R8"},     {PixelFormat::kYuyv, "YUYV"},
    {PixelFormat::kNv12, "NV12"}, {PixelFormat::kYu12, "YU12"},   {PixelFormat::kYu12, "I420"},
    {PixelFormat::kYu12, "YUV420"},
};
}  // namespace

PixelFormat pixelFormatFromFourcc(std::uint32_t code) {
  if (code == fourcc('G', 'R', 'E', 'Y')) return PixelFormat::kGrey;
  if (code == fourcc('Y', 'U', 'Y', 'V')) return PixelFormat::kYuyv;
  if (code == fourcc('N', 'V', '1', '2')) return PixelFormat::kNv12;
  if (code == fourcc('Y', 'U', '1', '2')) return PixelFormat::kYu12;
  return PixelFormat::kUnknown;
}

std::uint32_t fourccOf(PixelFormat f) {
  switch (f) {
    case PixelFormat::kGrey: return fourcc('G', 'R', 'E', 'Y');
    case PixelFormat::kYuyv: return fourcc('Y', 'U', 'Y', 'V');
    case PixelFormat::kNv12: return fourcc('N', 'V', '1', '2');
    case PixelFormat::kYu12: return fourcc('Y', 'U', '1', '2');
    case PixelFormat::kUnknown: break;
  }
  return 0;
}

const char* pixelFormatName(PixelFormat f) {
  for (const FormatName& n : kNames) {
    if (n.format == f) return n.name;
  }
  return "unknown";
}

PixelFormat pixelFormatFromName(const char* name) {
  for (const FormatName& n : kNames) {
    if (name != nullptr && std::strcmp(n.name, name) == 0) return n.format;
  }
  return PixelFormat::kUnknown;
}

int minBytesPerLine(PixelFormat f, int width) { return f == PixelFormat::kYuyv ? 2 * width : width; }

std::size_t frameBytes(PixelFormat f, int width, int height, int bytes_per_line) {
  const int bpl = bytes_per_line > minBytesPerLine(f, width) ? bytes_per_line : minBytesPerLine(f, width);
  const std::size_t plane0 = std::size_t(bpl) * std::size_t(height);
  switch (f) {
    case PixelFormat::kGrey:
    case PixelFormat::kYuyv: return plane0;
    case PixelFormat::kNv12:
    case PixelFormat::kYu12: return plane0 + plane0 / 2;  // 4:2:0 chroma, same line pitch halved
    case PixelFormat::kUnknown: break;
  }
  return 0;
}

int lumaView(PixelFormat f, const std::uint8_t* data, std::size_t bytes, int width, int height, int bytes_per_line,
             ConstImageU8* out) {
  if (!lumaIsZeroCopy(f)) return -kEnotsup;
  if (data == nullptr || width <= 0 || height <= 0 || bytes_per_line < width) return -kEinval;
  // Only the Y plane is read: it must fit even if a driver cut the chroma short.
  if (std::size_t(bytes_per_line) * std::size_t(height - 1) + std::size_t(width) > bytes) return -kEinval;
  *out = ConstImageU8(data, width, height, bytes_per_line);
  return 0;
}

int extractYuyvLuma(const std::uint8_t* data, std::size_t bytes, int width, int height, int bytes_per_line,
                    ImageU8 dst) {
  if (data == nullptr || width <= 0 || height <= 0 || bytes_per_line < 2 * width) return -kEinval;
  if (dst.width != width || dst.height != height || dst.data == nullptr) return -kEinval;
  if (std::size_t(bytes_per_line) * std::size_t(height - 1) + 2 * std::size_t(width) > bytes) return -kEinval;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = data + std::size_t(y) * std::size_t(bytes_per_line);
    std::uint8_t* row = dst.row(y);
    for (int x = 0; x < width; ++x) row[x] = src[2 * x];
  }
  return 0;
}

}  // namespace mapfix::hal
