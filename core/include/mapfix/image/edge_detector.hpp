#pragma once
// Canny edges in fixed point, allocation-free: blur + Sobel fused into one separable pass over row
// bands, L1 magnitude, non-maximum suppression on a quantized direction, and hysteresis with an
// explicit stack in a buffer sized at init (no recursion, no heap).
//
// Fixed-point formats (all integer, identical on every target):
//   input        uint8 grey levels.
//   gradient     int16 gx, gy = 16 x (the 3x3 Sobel response of the blurred image); "Q4 Sobel units".
//                Blur radius 1 convolves [1 2 1]/4 in each axis (binomial, sigma 0.71 px), radius 2
//                [1 4 6 4 1]/16 (sigma 1.0 px); blur and Sobel fold into one kernel per axis
//                (smoothing [1 4 6 4 1], derivative [-1 -2 0 2 1] for radius 1), whose raw sum is
//                exactly 16 x the Sobel units for radius 1 and 256 x for radius 2 (shifted >> 4).
//                |gx|, |gy| <= 16 * 1020 = 16320.
//   magnitude    int16 |gx| + |gy| (L1, as cv::Canny's default) in Q4 Sobel units, <= 32640.
//   direction    2-bit sector from the tan(22.5 deg) test in Q15 (13573 / 32768).
//   thresholds   configured in plain Sobel units (what cv::Canny takes), scaled by 16 inside.
#include <cstdint>
#include <cstring>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

// One byte per pixel of the edge map.
namespace edge_code {
constexpr std::uint8_t kMask = 0x03;  // low bits: what the pixel is
constexpr std::uint8_t kNone = 0;
constexpr std::uint8_t kWeak = 1;  // above the low threshold, not (yet) connected to a strong pixel
constexpr std::uint8_t kEdge = 2;  // a final Canny edge pixel
constexpr int kSectorShift = 2;    // bits 2-3: the gradient sector, see EdgeSector
constexpr std::uint8_t kVisited = 0x10;  // scratch bit for the chain tracer
}  // namespace edge_code

// Quantized gradient direction (image axes, y down).
enum class EdgeSector : std::uint8_t {
  kHorizontal = 0,  // gradient along x: a vertical edge, neighbours left/right
  kDiagonalDown = 1,  // gx, gy same sign: neighbours (-1,-1), (+1,+1)
  kVertical = 2,      // gradient along y: a horizontal edge, neighbours up/down
  kDiagonalUp = 3,    // opposite signs: neighbours (+1,-1), (-1,+1)
};

inline EdgeSector edgeSector(std::uint8_t code) {
  return static_cast<EdgeSector>((code >> edge_code::kSectorShift) & 3);
}

struct CannyConfig {
  int blur_radius = 1;       // 0 (Sobel only), 1 (sigma 0.71 px) or 2 (sigma 1.0 px)
  int low_threshold = 30;    // L1 magnitude in Sobel units (x16 inside)
  int high_threshold = 80;   // strong seeds; must be >= low_threshold
};

class EdgeDetector {
 public:
  // Bytes of arena memory init() takes for a width x height image.
  static std::size_t requiredBytes(int width, int height);

  // Sizes every buffer once; frames of exactly this size are accepted afterwards.
  Status init(const CannyConfig& config, int width, int height, Arena& arena);
  // One frame: fills edgeMap() and magnitude(). Never allocates.
  Status detect(ConstImageU8 image);

  bool initialized() const { return width_ > 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  const CannyConfig& config() const { return config_; }
  // Edge codes; the view has a one-pixel border of kNone around it (reads at -1 and width are safe).
  // Writers may only set bits of non-zero codes (the tracer's kVisited): detect() does not rewrite
  // zero codes of chunks that stay flat from one frame to the next.
  ImageView<std::uint8_t> edgeMap() const { return edges_.sub(1, 1, width_, height_); }
  // L1 magnitude in Q4 Sobel units, with a one-pixel zero border like edgeMap().
  ImageView<const std::int16_t> magnitude() const { return ImageView<const std::int16_t>(mag_).sub(1, 1, width_, height_); }
  // Per row, one flag per full kCodeChunk-pixel chunk (width / kCodeChunk of them; the pixels past the last
  // full chunk are not covered): 0 when detect() left every code of the chunk zero, so a scan for edge pixels
  // may skip it without reading the edge map (most of a frame is flat).
  static constexpr int kCodeChunk = 32;
  const std::uint8_t* liveChunks(int y) const { return live_.data() + std::size_t(y) * std::size_t(width_ / kCodeChunk); }
  // Stack memory, free to reuse as scratch between detect() calls (the chain tracer does).
  Span<std::uint32_t> scratch() const { return stack_; }
  std::size_t edgeCount() const { return edge_count_; }

 private:
  void gradientRow(ConstImageU8 image, int y);
  void suppressRow(int y);
  std::uint8_t* zeroMagRow(int y) const;
  void pushStrong(std::uint64_t strong, std::uint32_t first);  // kEdge bits of 8 codes from offset `first`
  void hysteresis(std::size_t top);

  CannyConfig config_;
  int width_ = 0;
  int height_ = 0;
  ImageView<std::uint8_t> edges_;   // (w + 2) x (h + 2)
  ImageView<std::int16_t> mag_;     // (w + 2) x (h + 2)
  Span<std::int16_t> col_s_;        // vertical smoothing sums, padded by the kernel radius
  Span<std::int16_t> col_d_;        // vertical derivative sums, padded
  Span<std::int16_t> gx_[2];        // gradients of the last two rows (NMS needs the middle one)
  Span<std::int16_t> gy_[2];
  Span<std::int16_t> u_[3];         // blur radius 1: [1 2 1] column sums of three rows, rolling
  Span<std::uint32_t> stack_;       // hysteresis stack: offsets into edges_, each pushed once
  Span<std::uint8_t> zero_mag_;     // per row and full 32-pixel chunk: whether mag_ / edges_ there are all 0
  Span<std::uint8_t> live_;         // per row and full chunk: whether NMS may have left a non-zero code
  std::size_t stack_top_ = 0;
  std::size_t edge_count_ = 0;
};

// The neighbour step of a sector, as used by NMS and subpixelOffsetQ8.
inline void sectorStep(EdgeSector sector, int* dx, int* dy) {
  static constexpr int kDx[4] = {1, 1, 0, -1};
  static constexpr int kDy[4] = {0, 1, 1, 1};
  *dx = kDx[static_cast<int>(sector)];
  *dy = kDy[static_cast<int>(sector)];
}

// The vertex of the parabola through magnitudes a, m, b at -1, 0, +1, in 1/256 of the step, clamped to
// [-128, 128]; 0 unless m is a maximum (curvature < 0).
inline int parabolaOffsetQ8(int a, int m, int b) {
  const int curvature = a - 2 * m + b;  // < 0 at a maximum
  if (curvature >= 0) return 0;
  // The integer quotient, truncated towards zero, through a double division: |numerator| < 2^24, so
  // the correctly rounded double quotient never crosses an integer the exact one does not reach, and
  // the truncation equals C++'s integer division on every target; it pipelines where idiv does not.
  const int off = static_cast<int>(double(128 * (a - b)) / double(curvature));
  return off < -128 ? -128 : (off > 128 ? 128 : off);
}

// Parabolic sub-pixel offset of an edge pixel across the edge, in 1/256 of the step to the NMS
// neighbour (range [-128, 128]); the step is (1,0), (1,1), (0,1) or (-1,1) by sector.
inline int subpixelOffsetQ8(ImageView<const std::int16_t> magnitude, int x, int y, EdgeSector sector) {
  int dx, dy;
  sectorStep(sector, &dx, &dy);
  return parabolaOffsetQ8(magnitude.at(x - dx, y - dy), magnitude.at(x, y), magnitude.at(x + dx, y + dy));
}

// Sub-pixel edge points of the detector's last frame with the two views resolved once, for the loops that
// take one per edge pixel (the segments' moments, the features' walks): the same integers as
// subpixelOffsetQ8, with the neighbour steps as precomputed offsets into the magnitude rows.
class EdgePointReader {
 public:
  explicit EdgePointReader(const EdgeDetector& detector)
      : codes_(detector.edgeMap()), mag_(detector.magnitude()),
        step_{1, mag_.stride + 1, mag_.stride, mag_.stride - 1} {}
  // Edge pixel (x, y) moved across the edge by its sub-pixel offset, in Q8 (1/256 px).
  void pointQ8(int x, int y, std::int64_t* x_q8, std::int64_t* y_q8) const {
    const int sector = (codes_.data[y * codes_.stride + x] >> edge_code::kSectorShift) & 3;
    const std::int16_t* m = mag_.data + y * mag_.stride + x;
    const int off = parabolaOffsetQ8(m[-step_[sector]], m[0], m[step_[sector]]);
    static constexpr int kDx[4] = {1, 1, 0, -1};
    static constexpr int kDy[4] = {0, 1, 1, 1};
    *x_q8 = std::int64_t(x) * 256 + off * kDx[sector];
    *y_q8 = std::int64_t(y) * 256 + off * kDy[sector];
  }

 private:
  ImageView<const std::uint8_t> codes_;
  ImageView<const std::int16_t> mag_;
  std::ptrdiff_t step_[4];
};

// Edge pixel (x, y) of the detector's last frame moved across the edge by its sub-pixel offset,
// in Q8 (1/256 px).
inline void edgePointQ8(const EdgeDetector& detector, int x, int y, std::int64_t* x_q8, std::int64_t* y_q8) {
  EdgePointReader(detector).pointQ8(x, y, x_q8, y_q8);
}

// Word-at-a-time scans of code bytes: eight codes as one little-endian word (byte i = code x + i).
constexpr std::uint64_t kBit1PerByte = 0x0202020202020202ull;  // kEdge's bit in every byte
inline std::uint64_t loadCodes(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);  // one unaligned load
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  w = __builtin_bswap64(w);
#endif
  return w;
}
// Index of the lowest byte with a set bit in a non-zero word.
inline int firstByte(std::uint64_t w) { return __builtin_ctzll(w) >> 3; }

}  // namespace mapfix
