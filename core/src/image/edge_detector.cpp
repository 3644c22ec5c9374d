#include "mapfix/image/edge_detector.hpp"

#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace mapfix {
namespace {

// On x86-64 the per-pixel kernels are also compiled for AVX2 and picked at load time (GCC function
// multi-versioning, as OpenCV dispatches its own kernels); the integer results are identical, only
// the register width differs. Other targets use their baseline SIMD (NEON on aarch64).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define MAPFIX_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MAPFIX_SIMD_CLONES
#endif
#define MAPFIX_INLINE inline __attribute__((always_inline))

constexpr int kMaxHalfWidth = 3;  // kernel half width = blur radius + 1 (Sobel's own radius)
constexpr int kTan22Q16 = 27146;  // tan(22.5 deg) * 2^16

// Blur folded into Sobel: smoothing = binomial(2 + 2r), derivative = binomial(2r) * [-1 0 1].
template <int K>
struct Kernel;
template <>
struct Kernel<1> {  // no blur: plain Sobel, raw response = 1 x Sobel units
  static constexpr int s[3] = {1, 2, 1};
  static constexpr int d[3] = {-1, 0, 1};
  static int toQ4(int raw) { return raw * 16; }
};
template <>
struct Kernel<2> {  // [1 2 1]/4 blur: raw response = 16 x Sobel units
  static constexpr int s[5] = {1, 4, 6, 4, 1};
  static constexpr int d[5] = {-1, -2, 0, 2, 1};
  static int toQ4(int raw) { return raw; }
};
template <>
struct Kernel<3> {  // [1 4 6 4 1]/16 blur: raw = 256 x Sobel units; >> 4 floors (arithmetic shift)
  static constexpr int s[7] = {1, 6, 15, 20, 15, 6, 1};
  static constexpr int d[7] = {-1, -4, -5, 0, 5, 4, 1};
  static int toQ4(int raw) { return raw >> 4; }
};

// Vertical pass: per column, the smoothing and derivative sums over 2K + 1 rows, in int16 lanes
// (max |sum| is 64 * 255 = 16320), so the compiler packs 8 columns per SSE2 / NEON register.
template <int K>
MAPFIX_INLINE void verticalPass(const std::uint8_t* const* rows, int width, std::int16_t* __restrict col_s,
                  std::int16_t* __restrict col_d) {
  for (int x = 0; x < width; ++x) {
    std::int16_t s = 0, d = 0;
    for (int k = 0; k < 2 * K + 1; ++k) {
      const std::int16_t v = rows[k][x];
      s = std::int16_t(s + std::int16_t(Kernel<K>::s[k] * v));
      d = std::int16_t(d + std::int16_t(Kernel<K>::d[k] * v));
    }
    col_s[x] = s;
    col_d[x] = d;
  }
}

// Horizontal pass of pixels [x0, x1) over the padded column sums: gx = derivative of the smoothing
// sums, gy = smoothing of the derivative sums; magnitude = |gx| + |gy| (<= 32640). Radius 0 and 1
// stay in int16 (raw |g| <= 12240); radius 2 needs int32 before its >> 4.
template <int K>
MAPFIX_INLINE void horizontalSpan(const std::int16_t* __restrict col_s, const std::int16_t* __restrict col_d,
                                  int x0, int x1, std::int16_t* __restrict gx, std::int16_t* __restrict gy,
                                  std::int16_t* __restrict mag) {
  using Acc = std::conditional_t<K == 3, int, std::int16_t>;
  for (int x = x0; x < x1; ++x) {
    Acc sx = 0, sy = 0;
    for (int k = 0; k < 2 * K + 1; ++k) {
      sx = Acc(sx + Acc(Kernel<K>::d[k] * col_s[x + k]));
      sy = Acc(sy + Acc(Kernel<K>::s[k] * col_d[x + k]));
    }
    const std::int16_t qx = std::int16_t(Kernel<K>::toQ4(sx)), qy = std::int16_t(Kernel<K>::toQ4(sy));
    gx[x] = qx;
    gy[x] = qy;
    mag[x] = std::int16_t((qx < 0 ? -qx : qx) + (qy < 0 ? -qy : qy));
  }
}

// Whether the kChunk outputs from x0 see only a flat patch: every column sum they read has a zero
// derivative sum and the same smoothing sum, so both responses are 0 (the derivative taps sum to 0).
constexpr int kChunk = EdgeDetector::kCodeChunk;
constexpr std::uint8_t kZeroMag = 1, kZeroCodes = 2;
template <int K>
MAPFIX_INLINE bool flatChunk(const std::int16_t* __restrict col_s, const std::int16_t* __restrict col_d, int x0) {
  const std::int16_t c = col_s[x0];
  std::int16_t any = 0;
  // Two overlapping 32-wide windows cover [x0, x0 + kChunk + 2K) in a loop that vectorizes whole.
  const std::int16_t* s = col_s + x0;
  const std::int16_t* d = col_d + x0;
  for (int i = 0; i < kChunk; ++i)
    any = std::int16_t(any | d[i] | d[i + 2 * K] | (s[i] ^ c) | (s[i + 2 * K] ^ c));
  return any == 0;
}

// Most of a frame is flat (uniform walls and sky in a rendered view): such chunks get zeros without
// the kernel arithmetic, the same values the full pass computes for them. zero[c] records that chunk
// c of the magnitude row holds zeros (kZeroMag), and also its edge codes (kZeroCodes: it was zero in
// the last frame as well, so the last NMS wrote zero codes, which the tracer never marks), so neither
// is written again (the frame-sized buffers are mostly out of cache when a frame starts).
template <int K>
MAPFIX_INLINE void horizontalPass(const std::int16_t* __restrict col_s, const std::int16_t* __restrict col_d, int width,
                                  std::int16_t* __restrict gx, std::int16_t* __restrict gy,
                                  std::int16_t* __restrict mag, std::uint8_t* __restrict zero) {
  int x = 0;
  for (; x + kChunk <= width; x += kChunk, ++zero) {
    // gx and gy of a flat chunk are left as they are: suppressPass reads them only in chunks with a
    // magnitude above the low threshold, and its chunks are these (same kChunk, from x = 0).
    if (!flatChunk<K>(col_s, col_d, x)) {
      horizontalSpan<K>(col_s, col_d, x, x + kChunk, gx, gy, mag);
      *zero = 0;
    } else if (*zero == 0) {
      std::memset(mag + x, 0, kChunk * sizeof(std::int16_t));
      *zero = kZeroMag;
    } else {
      *zero = kZeroCodes;
    }
  }
  horizontalSpan<K>(col_s, col_d, x, width, gx, gy, mag);
}

// Non-maximum suppression of pixels [x0, x1) of one row, written with int16 masks (0 / -1) instead
// of branches so it vectorizes (8 pixels per SSE2 / NEON register): the sector from the tan(22.5 deg)
// test (0.41421 in Q16 through a high-half multiply), the two neighbours across the edge, and the
// code byte. Ties: on the axis sectors the later neighbour may equal m, as in cv::Canny.
MAPFIX_INLINE void suppressSpan(const std::int16_t* __restrict mu, const std::int16_t* __restrict m0,
                                const std::int16_t* __restrict md, const std::int16_t* __restrict gx,
                                const std::int16_t* __restrict gy, int x0, int x1, std::int16_t low,
                                std::int16_t high, std::uint8_t* __restrict e) {
  using I16 = std::int16_t;
  for (int x = x0; x < x1; ++x) {
    const I16 m = m0[x], g = gx[x], h = gy[x];
    const I16 ax = I16(g < 0 ? -g : g), ay = I16(h < 0 ? -h : h);
    const I16 t22 = I16((int(ax) * kTan22Q16) >> 16);
    const I16 horizontal = I16(-(ay < t22));
    const I16 vertical = I16(-(I16(ay - ax) > I16(ax + t22)));  // ay > (2 + 0.41421) ax, without overflow
    const I16 opposite = I16((g ^ h) >> 15);                      // -1: gx, gy of opposite signs
    const I16 da = I16((mu[x - 1] & ~opposite) | (mu[x + 1] & opposite));
    const I16 db = I16((md[x + 1] & ~opposite) | (md[x - 1] & opposite));
    const I16 a = I16((m0[x - 1] & horizontal) | (~horizontal & ((mu[x] & vertical) | (da & ~vertical))));
    const I16 b = I16((m0[x + 1] & horizontal) | (~horizontal & ((md[x] & vertical) | (db & ~vertical))));
    const I16 axis = I16(horizontal | vertical);
    const I16 is_max = I16(-(m > low) & -(m > a) & (-(m > b) | (axis & -(m == b))));
    const I16 sector = I16((vertical & 2) | (~axis & (1 | (opposite & 2))));  // EdgeSector
    const I16 kind = I16(edge_code::kWeak + (m > high));                       // kWeak or kEdge
    e[x] = std::uint8_t(is_max & (kind | (sector << edge_code::kSectorShift)));
  }
}

// Most of a frame is flat: a chunk of pixels none of which is above the low threshold cannot hold a
// maximum, so it gets zero codes without the sector and neighbour work (the same codes the full
// test gives it); live[c] says whether chunk c may hold a non-zero code. Returns whether the row has
// a strong (kEdge) pixel.
MAPFIX_SIMD_CLONES bool suppressPass(const std::int16_t* __restrict mu, const std::int16_t* __restrict m0,
                                     const std::int16_t* __restrict md, const std::int16_t* __restrict gx,
                                     const std::int16_t* __restrict gy, int width, std::int16_t low,
                                     std::int16_t high, const std::uint8_t* __restrict zero,
                                     std::uint8_t* __restrict live, std::uint8_t* __restrict e) {
  std::int16_t row_max = 0;
  int x = 0;
  for (; x + kChunk <= width; x += kChunk, ++zero, ++live) {
    *live = 0;
    if (*zero != 0) {  // all magnitudes 0: no need to read them
      if (*zero == kZeroMag) std::memset(e + x, 0, kChunk);
      continue;
    }
    std::int16_t chunk_max = 0;
    for (int i = 0; i < kChunk; ++i) chunk_max = m0[x + i] > chunk_max ? m0[x + i] : chunk_max;
    row_max = chunk_max > row_max ? chunk_max : row_max;
    if (chunk_max > low) {
      suppressSpan(mu, m0, md, gx, gy, x, x + kChunk, low, high, e);
      *live = 1;
    } else {
      std::memset(e + x, 0, kChunk);
    }
  }
  suppressSpan(mu, m0, md, gx, gy, x, width, low, high, e);
  for (; x < width; ++x) row_max = m0[x] > row_max ? m0[x] : row_max;
  return row_max > high;
}

template <int K>
MAPFIX_INLINE void gradientRowK(ConstImageU8 image, int y, std::int16_t* col_s, std::int16_t* col_d, std::int16_t* gx,
                  std::int16_t* gy, std::int16_t* mag, std::uint8_t* zero) {
  const std::uint8_t* rows[2 * K + 1];
  for (int k = 0; k < 2 * K + 1; ++k) {
    int r = y + k - K;
    r = r < 0 ? 0 : (r >= image.height ? image.height - 1 : r);  // replicated border
    rows[k] = image.row(r);
  }
  verticalPass<K>(rows, image.width, col_s + K, col_d + K);
  for (int k = 0; k < K; ++k) {  // replicate the column sums = replicate the image's columns
    col_s[k] = col_s[K];
    col_d[k] = col_d[K];
    col_s[K + image.width + k] = col_s[K + image.width - 1];
    col_d[K + image.width + k] = col_d[K + image.width - 1];
  }
  horizontalPass<K>(col_s, col_d, image.width, gx, gy, mag, zero);
}

// One multi-versioned entry per kernel size (target_clones does not apply to templates).
MAPFIX_SIMD_CLONES void gradientRow1(ConstImageU8 image, int y, std::int16_t* col_s, std::int16_t* col_d,
                                     std::int16_t* gx, std::int16_t* gy, std::int16_t* mag, std::uint8_t* zero) {
  gradientRowK<1>(image, y, col_s, col_d, gx, gy, mag, zero);
}
MAPFIX_SIMD_CLONES void gradientRow3(ConstImageU8 image, int y, std::int16_t* col_s, std::int16_t* col_d,
                                     std::int16_t* gx, std::int16_t* gy, std::int16_t* mag, std::uint8_t* zero) {
  gradientRowK<3>(image, y, col_s, col_d, gx, gy, mag, zero);
}

// The default radius (blur [1 2 1]) in factored form: both of its vertical kernels share the factor
// [1 2 1] ([1 4 6 4 1] = [1 2 1] * [1 2 1], [-1 -2 0 2 1] = [1 2 1] * [-1 0 1]), so with u_r the [1 2 1]
// sum of rows r - 1, r, r + 1 (replicated), col_s = u_{y-1} + 2 u_y + u_{y+1} and col_d = u_{y+1} -
// u_{y-1}. Each row's u is made once (from three image rows) and reused by the next two output rows:
// fewer operations per pixel than five taps twice, and the same integers (every sum fits int16).
MAPFIX_INLINE void binomialRow(const std::uint8_t* __restrict a, const std::uint8_t* __restrict b,
                               const std::uint8_t* __restrict c, int width, std::int16_t* __restrict u) {
  for (int x = 0; x < width; ++x) u[x] = std::int16_t(a[x] + 2 * b[x] + c[x]);
}

MAPFIX_SIMD_CLONES void binomialRowClone(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
                                         int width, std::int16_t* u) {
  binomialRow(a, b, c, width, u);
}

// u_next = the [1 2 1] of rows (a, b, c); then the column sums of the output row from u_prev, u_mid and
// u_next, padded by 2 like verticalPass<2>'s, and the horizontal pass.
MAPFIX_SIMD_CLONES void gradientRow2Factored(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
                                             const std::int16_t* __restrict u_prev,
                                             const std::int16_t* __restrict u_mid, std::int16_t* __restrict u_next,
                                             int width, std::int16_t* __restrict col_s,
                                             std::int16_t* __restrict col_d, std::int16_t* gx, std::int16_t* gy,
                                             std::int16_t* mag, std::uint8_t* zero) {
  for (int x = 0; x < width; ++x) {
    const std::int16_t n = std::int16_t(a[x] + 2 * b[x] + c[x]);
    u_next[x] = n;
    col_s[x + 2] = std::int16_t(u_prev[x] + 2 * u_mid[x] + n);
    col_d[x + 2] = std::int16_t(n - u_prev[x]);
  }
  for (int k = 0; k < 2; ++k) {
    col_s[k] = col_s[2];
    col_d[k] = col_d[2];
    col_s[2 + width + k] = col_s[2 + width - 1];
    col_d[2 + width + k] = col_d[2 + width - 1];
  }
  horizontalPass<2>(col_s, col_d, width, gx, gy, mag, zero);
}

const std::uint8_t* clampedRow(ConstImageU8 image, int r) {
  return image.row(r < 0 ? 0 : (r >= image.height ? image.height - 1 : r));  // replicated border
}

}  // namespace

std::size_t EdgeDetector::requiredBytes(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  const std::size_t padded = std::size_t(width + 2) * std::size_t(height + 2);
  const std::size_t row = std::size_t(width) + 2 * kMaxHalfWidth;
  const std::size_t chunks = std::size_t(height) * std::size_t(width / kChunk) + 1;
  return padded * (1 + 2 + 4) + row * 2 * 2 + std::size_t(width) * 2 * 7 + chunks * 2 + 16 * 13;
}

Status EdgeDetector::init(const CannyConfig& config, int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > 32767 || height > 32767) return Status::kInvalidArgument;
  if (config.blur_radius < 0 || config.blur_radius > 2 || config.low_threshold < 0 ||
      config.high_threshold < config.low_threshold || config.high_threshold > 2040)
    return Status::kInvalidArgument;
  const int pw = width + 2, ph = height + 2;
  const std::size_t padded = std::size_t(pw) * std::size_t(ph);
  const std::size_t row = std::size_t(width) + 2 * kMaxHalfWidth;
  Span<std::uint8_t> edges = arena.allocate<std::uint8_t>(padded);
  Span<std::int16_t> mag = arena.allocate<std::int16_t>(padded);
  col_s_ = arena.allocate<std::int16_t>(row);
  col_d_ = arena.allocate<std::int16_t>(row);
  for (int i = 0; i < 2; ++i) {
    gx_[i] = arena.allocate<std::int16_t>(std::size_t(width));
    gy_[i] = arena.allocate<std::int16_t>(std::size_t(width));
  }
  for (Span<std::int16_t>& u : u_) u = arena.allocate<std::int16_t>(std::size_t(width));
  stack_ = arena.allocate<std::uint32_t>(padded);
  zero_mag_ = arena.allocate<std::uint8_t>(std::size_t(height) * std::size_t(width / kChunk) + 1);
  live_ = arena.allocate<std::uint8_t>(std::size_t(height) * std::size_t(width / kChunk) + 1);
  if (edges.empty() || mag.empty() || col_s_.empty() || col_d_.empty() || gx_[1].empty() || gy_[1].empty() ||
      u_[2].empty() || stack_.empty() || zero_mag_.empty() || live_.empty())
    return Status::kCapacityExceeded;
  for (std::uint8_t& z : zero_mag_) z = kZeroCodes;  // the arena zero-initialized mag_ and edges_
  edges_ = ImageView<std::uint8_t>(edges.data(), pw, ph);
  mag_ = ImageView<std::int16_t>(mag.data(), pw, ph);
  config_ = config;
  width_ = width;
  height_ = height;
  return Status::kOk;  // the arena zero-initialized the borders, which detect() never writes
}

std::uint8_t* EdgeDetector::zeroMagRow(int y) const {
  return zero_mag_.data() + std::size_t(y) * std::size_t(width_ / kChunk);
}

void EdgeDetector::gradientRow(ConstImageU8 image, int y) {
  std::int16_t* gx = gx_[y & 1].data();
  std::int16_t* gy = gy_[y & 1].data();
  std::int16_t* mag = mag_.row(y + 1) + 1;
  std::uint8_t* zero = zeroMagRow(y);
  switch (config_.blur_radius) {
    case 0: gradientRow1(image, y, col_s_.data(), col_d_.data(), gx, gy, mag, zero); break;
    case 1: {  // u_r lives in slot (r + 1) % 3; detect() made u_{-1} and u_0
      std::int16_t* u_next = u_[(y + 2) % 3].data();
      gradientRow2Factored(clampedRow(image, y), clampedRow(image, y + 1), clampedRow(image, y + 2),
                           u_[y % 3].data(), u_[(y + 1) % 3].data(), u_next, image.width, col_s_.data(),
                           col_d_.data(), gx, gy, mag, zero);
      break;
    }
    default: gradientRow3(image, y, col_s_.data(), col_d_.data(), gx, gy, mag, zero); break;
  }
}

// Non-maximum suppression of image row y (its gradients are in slot y & 1, the magnitudes of rows
// y - 1 .. y + 1 are final); then the strong maxima go onto the hysteresis stack.
void EdgeDetector::suppressRow(int y) {
  const std::int16_t* m0 = mag_.row(y + 1) + 1;
  std::uint8_t* e = edges_.row(y + 1) + 1;
  std::uint8_t* live = live_.data() + std::size_t(y) * std::size_t(width_ / kChunk);
  const bool any_strong =
      suppressPass(m0 - mag_.stride, m0, m0 + mag_.stride, gx_[y & 1].data(), gy_[y & 1].data(), width_,
                   std::int16_t(config_.low_threshold * 16), std::int16_t(config_.high_threshold * 16), zeroMagRow(y),
                   live, e);
  if (!any_strong) return;  // no magnitude above the high threshold: no kEdge code in the row
  const std::uint32_t base = static_cast<std::uint32_t>((y + 1) * edges_.stride + 1);
  int x = 0;
  static_assert(kChunk == 32, "the strong-pixel scan reads a chunk as four 8-code words");
  for (; x + 32 <= width_; x += 32) {  // eight codes per word; kEdge has bit 1 set, kWeak not
    if (live[x / 32] == 0) continue;  // only zero codes
    const std::uint64_t any =
        (loadCodes(e + x) | loadCodes(e + x + 8) | loadCodes(e + x + 16) | loadCodes(e + x + 24)) & kBit1PerByte;
    if (any == 0) continue;  // four words at once: strong pixels are sparse even in a busy row
    for (int w = x; w < x + 32; w += 8) pushStrong(loadCodes(e + w) & kBit1PerByte, base + std::uint32_t(w));
  }
  for (; x + 8 <= width_; x += 8) pushStrong(loadCodes(e + x) & kBit1PerByte, base + std::uint32_t(x));
  for (; x < width_; ++x)
    if ((e[x] & edge_code::kMask) == edge_code::kEdge) stack_[stack_top_++] = base + static_cast<std::uint32_t>(x);
}

void EdgeDetector::pushStrong(std::uint64_t strong, std::uint32_t first) {
  for (; strong != 0; strong &= strong - 1) stack_[stack_top_++] = first + static_cast<std::uint32_t>(firstByte(strong));
}

// Grows strong pixels into 8-connected weak ones. Every pixel is pushed at most once (it turns
// strong before the push), so a stack of one slot per pixel can never overflow.
void EdgeDetector::hysteresis(std::size_t top) {
  std::uint8_t* e = edges_.data;
  const std::ptrdiff_t s = edges_.stride;
  const std::ptrdiff_t offsets[8] = {-s - 1, -s, -s + 1, -1, 1, s - 1, s, s + 1};
  std::size_t count = top;
  while (top > 0) {
    const std::uint32_t p = stack_[--top];
    for (std::ptrdiff_t o : offsets) {
      std::uint8_t& n = e[std::ptrdiff_t(p) + o];
      if ((n & edge_code::kMask) == edge_code::kWeak) {
        n = static_cast<std::uint8_t>((n & ~edge_code::kMask) | edge_code::kEdge);
        stack_[top++] = static_cast<std::uint32_t>(std::ptrdiff_t(p) + o);
        ++count;
      }
    }
  }
  edge_count_ = count;
}

Status EdgeDetector::detect(ConstImageU8 image) {
  if (!initialized()) return Status::kInvalidArgument;
  if (!image.valid() || image.width != width_ || image.height != height_) return Status::kInvalidArgument;
  stack_top_ = 0;
  if (config_.blur_radius == 1)
    for (int r = -1; r <= 0; ++r)
      binomialRowClone(clampedRow(image, r - 1), clampedRow(image, r), clampedRow(image, r + 1), width_,
                       u_[r + 1].data());
  for (int y = 0; y < height_; ++y) {
    gradientRow(image, y);
    if (y >= 1) suppressRow(y - 1);
  }
  suppressRow(height_ - 1);
  hysteresis(stack_top_);
  return Status::kOk;
}

}  // namespace mapfix
