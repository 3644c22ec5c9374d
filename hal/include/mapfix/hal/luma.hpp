#pragma once
// Luma plane of a camera buffer, without copying where the layout allows: GREY, NV12 and YU12
// (I420) start with a full-resolution 8-bit Y plane, so the view points into the driver's buffer.
// YUYV interleaves Y with chroma; its luma needs one pass into a caller-owned buffer. Pure (no OS).
#include <cstddef>
#include <cstdint>

#include "mapfix/base/image_view.hpp"

namespace mapfix::hal {

enum class PixelFormat : std::uint8_t { kUnknown, kGrey, kYuyv, kNv12, kYu12 };

constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return std::uint32_t(std::uint8_t(a)) | (std::uint32_t(std::uint8_t(b)) << 8) |
         (std::uint32_t(std::uint8_t(c)) << 16) | (std::uint32_t(std::uint8_t(d)) << 24);
}
// V4L2 / DRM fourcc codes: GREY, YUYV, NV12, YU12 (libcamera's R8, YUYV, NV12, YUV420).
PixelFormat pixelFormatFromFourcc(std::uint32_t code);
std::uint32_t fourccOf(PixelFormat f);
const char* pixelFormatName(PixelFormat f);
// "GREY", "YUYV", "NV12", "YU12" (also "I420", "YUV420", "R8"); kUnknown otherwise.
PixelFormat pixelFormatFromName(const char* name);
inline bool lumaIsZeroCopy(PixelFormat f) { return f == PixelFormat::kGrey || f == PixelFormat::kNv12 || f == PixelFormat::kYu12; }
// Bytes per line of the first plane at a given width, when the driver reports none.
int minBytesPerLine(PixelFormat f, int width);
// Bytes a whole frame needs (all planes) at width x height with `bytes_per_line` for plane 0.
std::size_t frameBytes(PixelFormat f, int width, int height, int bytes_per_line);

// The Y plane as a view into `data` (GREY/NV12/YU12). -EINVAL for sizes that do not fit in
// `bytes`, -ENOTSUP for YUYV (use extractYuyvLuma) or an unknown format; 0 on success.
int lumaView(PixelFormat f, const std::uint8_t* data, std::size_t bytes, int width, int height, int bytes_per_line,
             ConstImageU8* out);
// Copies the Y samples of a YUYV buffer into `dst` (dst.width/height must match); 0 or -EINVAL.
int extractYuyvLuma(const std::uint8_t* data, std::size_t bytes, int width, int height, int bytes_per_line,
                    ImageU8 dst);

}  // namespace mapfix::hal
