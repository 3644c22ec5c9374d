#include "mapfix/image/edge_detector.hpp"

#include <cstdlib>

namespace mapfix {
namespace {

constexpr int kMaxHalfWidth = 3;  // kernel half width = blur radius + 1 (Sobel's own radius)
constexpr int kTan22Q15 = 13573;  // tan(22.5 deg) * 2^15, as cv::Canny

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

// Vertical pass: per column, the smoothing and derivative sums over 2K + 1 rows. Max |sum| is
// 64 * 255, so int16 holds both.
template <int K>
void verticalPass(const std::uint8_t* const* rows, int width, std::int16_t* __restrict col_s,
                  std::int16_t* __restrict col_d) {
  for (int x = 0; x < width; ++x) {
    int s = 0, d = 0;
    for (int k = 0; k < 2 * K + 1; ++k) {
      const int v = rows[k][x];
      s += Kernel<K>::s[k] * v;
      d += Kernel<K>::d[k] * v;
    }
    col_s[x] = static_cast<std::int16_t>(s);
    col_d[x] = static_cast<std::int16_t>(d);
  }
}

// Horizontal pass over the padded column sums: gx = derivative of the smoothing sums, gy =
// smoothing of the derivative sums; magnitude = |gx| + |gy| (<= 32640).
template <int K>
void horizontalPass(const std::int16_t* __restrict col_s, const std::int16_t* __restrict col_d, int width,
                    std::int16_t* __restrict gx, std::int16_t* __restrict gy, std::int16_t* __restrict mag) {
  for (int x = 0; x < width; ++x) {
    int sx = 0, sy = 0;
    for (int k = 0; k < 2 * K + 1; ++k) {
      sx += Kernel<K>::d[k] * col_s[x + k];
      sy += Kernel<K>::s[k] * col_d[x + k];
    }
    const int qx = Kernel<K>::toQ4(sx), qy = Kernel<K>::toQ4(sy);
    gx[x] = static_cast<std::int16_t>(qx);
    gy[x] = static_cast<std::int16_t>(qy);
    mag[x] = static_cast<std::int16_t>(std::abs(qx) + std::abs(qy));
  }
}

template <int K>
void gradientRowK(ConstImageU8 image, int y, std::int16_t* col_s, std::int16_t* col_d, std::int16_t* gx,
                  std::int16_t* gy, std::int16_t* mag) {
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
  horizontalPass<K>(col_s, col_d, image.width, gx, gy, mag);
}

}  // namespace

void sectorStep(EdgeSector sector, int* dx, int* dy) {
  static constexpr int kDx[4] = {1, 1, 0, -1};
  static constexpr int kDy[4] = {0, 1, 1, 1};
  *dx = kDx[static_cast<int>(sector)];
  *dy = kDy[static_cast<int>(sector)];
}

int subpixelOffsetQ8(ImageView<const std::int16_t> magnitude, int x, int y, EdgeSector sector) {
  int dx, dy;
  sectorStep(sector, &dx, &dy);
  const int a = magnitude.at(x - dx, y - dy), m = magnitude.at(x, y), b = magnitude.at(x + dx, y + dy);
  const int curvature = a - 2 * m + b;  // < 0 at a maximum
  if (curvature >= 0) return 0;
  const int off = 128 * (a - b) / curvature;
  return off < -128 ? -128 : (off > 128 ? 128 : off);
}

void edgePointQ8(const EdgeDetector& detector, int x, int y, std::int64_t* x_q8, std::int64_t* y_q8) {
  const EdgeSector sector = edgeSector(detector.edgeMap().at(x, y));
  int dx, dy;
  sectorStep(sector, &dx, &dy);
  const int off = subpixelOffsetQ8(detector.magnitude(), x, y, sector);
  *x_q8 = std::int64_t(x) * 256 + off * dx;
  *y_q8 = std::int64_t(y) * 256 + off * dy;
}

std::size_t EdgeDetector::requiredBytes(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  const std::size_t padded = std::size_t(width + 2) * std::size_t(height + 2);
  const std::size_t row = std::size_t(width) + 2 * kMaxHalfWidth;
  return padded * (1 + 2 + 4) + row * 2 * 2 + std::size_t(width) * 2 * 4 + 16 * 8;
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
  stack_ = arena.allocate<std::uint32_t>(padded);
  if (edges.empty() || mag.empty() || col_s_.empty() || col_d_.empty() || gx_[1].empty() || gy_[1].empty() ||
      stack_.empty())
    return Status::kCapacityExceeded;
  edges_ = ImageView<std::uint8_t>(edges.data(), pw, ph);
  mag_ = ImageView<std::int16_t>(mag.data(), pw, ph);
  config_ = config;
  width_ = width;
  height_ = height;
  return Status::kOk;  // the arena zero-initialized the borders, which detect() never writes
}

void EdgeDetector::gradientRow(ConstImageU8 image, int y) {
  std::int16_t* gx = gx_[y & 1].data();
  std::int16_t* gy = gy_[y & 1].data();
  std::int16_t* mag = mag_.row(y + 1) + 1;
  switch (config_.blur_radius) {
    case 0: gradientRowK<1>(image, y, col_s_.data(), col_d_.data(), gx, gy, mag); break;
    case 1: gradientRowK<2>(image, y, col_s_.data(), col_d_.data(), gx, gy, mag); break;
    default: gradientRowK<3>(image, y, col_s_.data(), col_d_.data(), gx, gy, mag); break;
  }
}

// Non-maximum suppression of image row y (its gradients are in slot y & 1, the magnitudes of rows
// y - 1 .. y + 1 are final). Strong maxima go straight onto the hysteresis stack.
void EdgeDetector::suppressRow(int y) {
  const int low = config_.low_threshold * 16, high = config_.high_threshold * 16;
  const std::int16_t* gx = gx_[y & 1].data();
  const std::int16_t* gy = gy_[y & 1].data();
  const std::int16_t* m0 = mag_.row(y + 1) + 1;
  const std::int16_t* mu = m0 - mag_.stride;
  const std::int16_t* md = m0 + mag_.stride;
  std::uint8_t* e = edges_.row(y + 1) + 1;
  const std::uint32_t base = static_cast<std::uint32_t>((y + 1) * edges_.stride + 1);
  for (int x = 0; x < width_; ++x) {
    const int m = m0[x];
    if (m <= low) {
      e[x] = edge_code::kNone;
      continue;
    }
    const int ax = std::abs(int(gx[x])), ay = std::abs(int(gy[x]));
    const int tg22x = ax * kTan22Q15, ys = ay << 15;
    int sector;
    bool is_max;
    if (ys < tg22x) {
      sector = 0;
      is_max = m > m0[x - 1] && m >= m0[x + 1];
    } else if (ys > tg22x + (ax << 16)) {  // tan(67.5) = 1 + 2 tan(22.5)
      sector = 2;
      is_max = m > mu[x] && m >= md[x];
    } else {
      const int s = (gx[x] ^ gy[x]) < 0 ? -1 : 1;
      sector = s > 0 ? 1 : 3;
      is_max = m > mu[x - s] && m > md[x + s];
    }
    if (!is_max) {
      e[x] = edge_code::kNone;
      continue;
    }
    const bool strong = m > high;
    e[x] = static_cast<std::uint8_t>((strong ? edge_code::kEdge : edge_code::kWeak) |
                                     (sector << edge_code::kSectorShift));
    if (strong) stack_[stack_top_++] = base + static_cast<std::uint32_t>(x);
  }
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
  for (int y = 0; y < height_; ++y) {
    gradientRow(image, y);
    if (y >= 1) suppressRow(y - 1);
  }
  suppressRow(height_ - 1);
  hysteresis(stack_top_);
  return Status::kOk;
}

}  // namespace mapfix
