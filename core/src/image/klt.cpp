#include "mapfix/image/klt.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix {

namespace {

constexpr int kMaxSide = 2 * KltConfig::kMaxRadius + 3;  // the window plus a gradient border
constexpr int kMaxWindow = kMaxSide * kMaxSide;

int levelSize(int size, int level) {
  for (int l = 0; l < level; ++l) size = (size + 1) / 2;
  return size;
}

std::size_t pyramidPixels(int width, int height, int levels) {
  std::size_t n = 0;
  for (int l = 0; l < levels; ++l) n += std::size_t(levelSize(width, l)) * std::size_t(levelSize(height, l));
  return n;
}

// The [1 2 1] x [1 2 1] / 16 blur of src around (2x, 2y), borders clamped.
void downsample(ConstImageU8 src, ImageU8 dst) {
  const int w = src.width, h = src.height;
  for (int y = 0; y < dst.height; ++y) {
    const std::uint8_t* r0 = src.row(std::max(2 * y - 1, 0));
    const std::uint8_t* r1 = src.row(std::min(2 * y, h - 1));
    const std::uint8_t* r2 = src.row(std::min(2 * y + 1, h - 1));
    std::uint8_t* out = dst.row(y);
    const auto col = [&](int c) { return int(r0[c]) + 2 * int(r1[c]) + int(r2[c]); };
    const auto clamped = [&](int x) {
      const int xm = std::max(2 * x - 1, 0), xc = std::min(2 * x, w - 1), xp = std::min(2 * x + 1, w - 1);
      return std::uint8_t((col(xm) + 2 * col(xc) + col(xp) + 8) >> 4);
    };
    // Columns 2x - 1 .. 2x + 1 are inside for 1 <= x <= (w - 2) / 2: no clamping there.
    const int inner_end = std::min(dst.width, (w - 2) / 2 + 1);
    out[0] = clamped(0);
    int left = inner_end > 1 ? col(1) : 0;
    for (int x = 1; x < inner_end; ++x) {
      const int right = col(2 * x + 1);
      out[x] = std::uint8_t((left + 2 * col(2 * x) + right + 8) >> 4);
      left = right;
    }
    for (int x = std::max(inner_end, 1); x < dst.width; ++x) out[x] = clamped(x);
  }
}

// Bilinear samples of img on the (2 radius + 1)^2 grid centred on (cx, cy), row-major into out;
// coordinates outside the image are clamped to its border.
void sampleWindow(ConstImageU8 img, double cx, double cy, int radius, float* out) {
  const double fx0 = std::floor(cx), fy0 = std::floor(cy);
  const int x0 = int(fx0) - radius, y0 = int(fy0) - radius, side = 2 * radius + 1;
  const float ax = float(cx - fx0), ay = float(cy - fy0);
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  const bool inside = x0 >= 0 && y0 >= 0 && x0 + side < img.width && y0 + side < img.height;
  for (int j = 0; j < side; ++j) {
    const int ya = inside ? y0 + j : std::clamp(y0 + j, 0, img.height - 1);
    const int yb = inside ? ya + 1 : std::clamp(y0 + j + 1, 0, img.height - 1);
    const std::uint8_t* ra = img.row(ya);
    const std::uint8_t* rb = img.row(yb);
    for (int i = 0; i < side; ++i) {
      const int xa = inside ? x0 + i : std::clamp(x0 + i, 0, img.width - 1);
      const int xb = inside ? xa + 1 : std::clamp(x0 + i + 1, 0, img.width - 1);
      out[j * side + i] = w00 * ra[xa] + w10 * ra[xb] + w01 * rb[xa] + w11 * rb[xb];
    }
  }
}

}  // namespace

std::size_t ImagePyramid::requiredBytes(int width, int height, int levels) {
  return pyramidPixels(width, height, levels) + 64 * std::size_t(levels);
}

Status ImagePyramid::init(int width, int height, int levels, Arena& arena) {
  if (width < 1 || height < 1 || levels < 1 || levels > KltConfig::kMaxLevels) return Status::kInvalidArgument;
  levels_ = levels;
  for (int l = 0; l < levels; ++l) {
    const int w = levelSize(width, l), h = levelSize(height, l);
    const Span<std::uint8_t> pixels = arena.allocate<std::uint8_t>(std::size_t(w) * std::size_t(h));
    if (arena.failed()) return Status::kCapacityExceeded;
    level_[l] = ImageU8(pixels.data(), w, h);
  }
  return Status::kOk;
}

void ImagePyramid::build(ConstImageU8 image) {
  for (int y = 0; y < level_[0].height; ++y) std::copy_n(image.row(y), level_[0].width, level_[0].row(y));
  for (int l = 1; l < levels_; ++l) downsample(level_[l - 1], level_[l]);
}

std::size_t KltTracker::requiredBytes(const KltConfig& config, int width, int height) {
  return 2 * ImagePyramid::requiredBytes(width, height, config.levels);
}

Status KltTracker::init(const KltConfig& config, int width, int height, Arena& arena) {
  if (config.window_radius < 1 || config.window_radius > KltConfig::kMaxRadius || config.max_iterations < 1) {
    return Status::kInvalidArgument;
  }
  config_ = config;
  frames_ = 0;
  current_ = 0;
  Status s = pyramid_[0].init(width, height, config.levels, arena);
  if (ok(s)) s = pyramid_[1].init(width, height, config.levels, arena);
  return s;
}

void KltTracker::setFrame(ConstImageU8 image) {
  current_ = 1 - current_;
  pyramid_[current_].build(image);
  frames_ = std::min(frames_ + 1, 2);
}

bool KltTracker::track(const Eigen::Vector2d& prev_uv, const Eigen::Vector2d& guess_uv, KltTrack* out) const {
  if (!hasPrevious()) return false;
  const ImagePyramid& prev = pyramid_[1 - current_];
  const ImagePyramid& cur = pyramid_[current_];
  Eigen::Vector2d back;
  double back_residual = 0.0;
  if (!trackOneWay(prev, cur, prev_uv, guess_uv, &out->uv, &out->residual)) return false;
  if (!trackOneWay(cur, prev, out->uv, prev_uv, &back, &back_residual)) return false;
  out->fb_error_px = (back - prev_uv).norm();
  return out->fb_error_px <= config_.max_fb_error_px && out->residual <= config_.max_residual;
}

// Coarse to fine: at each level the template and its gradient come from `from` around uv, and
// Gauss-Newton steps move the displacement until `to` matches it; the displacement doubles
// into the next finer level. The template's gradient stands in for the target's (Bouguet), so
// the 2x2 normal matrix is inverted once per level.
bool KltTracker::trackOneWay(const ImagePyramid& from, const ImagePyramid& to, const Eigen::Vector2d& uv,
                             const Eigen::Vector2d& guess, Eigen::Vector2d* out, double* residual) const {
  const int r = config_.window_radius, side = 2 * r + 1, n = side * side, top = from.levels() - 1;
  float patch[kMaxWindow], gx[kMaxWindow], gy[kMaxWindow], tmpl[kMaxWindow], target[kMaxWindow];
  Eigen::Vector2d d = (guess - uv) / double(1 << top);
  for (int level = top; level >= 0; --level) {
    const double scale = 1.0 / double(1 << level);
    const Eigen::Vector2d p = uv * scale;
    sampleWindow(from.level(level), p.x(), p.y(), r + 1, patch);
    double gxx = 0, gxy = 0, gyy = 0;
    for (int j = 0; j < side; ++j) {
      for (int i = 0; i < side; ++i) {
        const int k = j * side + i, c = (j + 1) * (side + 2) + (i + 1);
        tmpl[k] = patch[c];
        gx[k] = 0.5f * (patch[c + 1] - patch[c - 1]);
        gy[k] = 0.5f * (patch[c + side + 2] - patch[c - side - 2]);
        const double ix = double(gx[k]), iy = double(gy[k]);
        gxx += ix * ix;
        gxy += ix * iy;
        gyy += iy * iy;
      }
    }
    const double det = gxx * gyy - gxy * gxy;
    const double min_eig = 0.5 * (gxx + gyy - std::sqrt((gxx - gyy) * (gxx - gyy) + 4.0 * gxy * gxy)) / n;
    if (level == 0 && min_eig < config_.min_eigen) return false;
    if (det > 1e-9 * (gxx + gyy) * (gxx + gyy) && det > 0.0) {
      for (int it = 0; it < config_.max_iterations; ++it) {
        const Eigen::Vector2d q = p + d;
        sampleWindow(to.level(level), q.x(), q.y(), r, target);
        double bx = 0, by = 0;
        for (int k = 0; k < n; ++k) {
          const double e = double(tmpl[k] - target[k]);
          bx += e * double(gx[k]);
          by += e * double(gy[k]);
        }
        const Eigen::Vector2d eta((gyy * bx - gxy * by) / det, (gxx * by - gxy * bx) / det);
        d += eta;
        if (!d.allFinite()) return false;
        if (eta.norm() < config_.epsilon_px) break;
      }
    }
    if (level > 0) d *= 2.0;
  }
  *out = uv + d;
  const ConstImageU8 base = to.level(0);
  if (!(out->x() >= 0.0 && out->y() >= 0.0 && out->x() <= base.width - 1.0 && out->y() <= base.height - 1.0)) {
    return false;
  }
  sampleWindow(base, out->x(), out->y(), r, target);
  double sad = 0.0;
  for (int k = 0; k < n; ++k) sad += double(std::abs(tmpl[k] - target[k]));
  *residual = sad / n;
  return true;
}

float shiTomasiScore(ConstImageU8 image, int x, int y, int block_radius) {
  float sxx = 0, sxy = 0, syy = 0;
  for (int j = y - block_radius; j <= y + block_radius; ++j) {
    const std::uint8_t* a = image.row(j - 1);
    const std::uint8_t* b = image.row(j);
    const std::uint8_t* c = image.row(j + 1);
    for (int i = x - block_radius; i <= x + block_radius; ++i) {
      // Sobel / 8: a unit grey step per pixel gives a unit gradient.
      const float ix = float((a[i + 1] - a[i - 1]) + 2 * (b[i + 1] - b[i - 1]) + (c[i + 1] - c[i - 1])) * 0.125f;
      const float iy = float((c[i - 1] - a[i - 1]) + 2 * (c[i] - a[i]) + (c[i + 1] - a[i + 1])) * 0.125f;
      sxx += ix * ix;
      sxy += ix * iy;
      syy += iy * iy;
    }
  }
  const float count = float((2 * block_radius + 1) * (2 * block_radius + 1));
  return 0.5f * (sxx + syy - std::sqrt((sxx - syy) * (sxx - syy) + 4.0f * sxy * sxy)) / count;
}

}  // namespace mapfix
