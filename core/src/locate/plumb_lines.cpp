#include "mapfix/locate/plumb_lines.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace mapfix {

namespace {

// A run must have the step on at least this share of its rows: texture gives scattered aligned
// pixels along any line, a real edge a nearly continuous column of them.
constexpr double kMinRunDensity = 0.6;

// Central differences (x+1 minus x-1, y+1 minus y-1) at an inner pixel.
Eigen::Vector2i gradient(ConstImageU8 image, int x, int y) {
  return Eigen::Vector2i(int(image.at(x + 1, y)) - int(image.at(x - 1, y)),
                         int(image.at(x, y + 1)) - int(image.at(x, y - 1)));
}

}  // namespace

// Per-frame constants. Level frame: x north, y east, z down. A pixel's key is the tangent of its
// azimuth relative to the camera's horizontal forward direction h: (ray . s) / (ray . h), s = h
// turned a right angle about the down axis; both dot products are linear in (x, y, 1).
struct PlumbLineScanner::Geometry {
  Eigen::Vector3d key_num, key_den;  // key = key_num . (x, y, 1) / key_den . (x, y, 1)
  Eigen::Vector3d vp;                // the vertical vanishing point, homogeneous image coordinates
  Eigen::Matrix3d k_inv_t;           // K^-T (image line of a camera-frame plane normal)
  Eigen::Matrix3d camera_R_level;
  Eigen::Vector3d h, s;
  double key_min = 0, bin_width = 1;

  // The image direction of the plumb line through (x, y), pointing down the image.
  Eigen::Vector2d down(double x, double y) const {
    Eigen::Vector2d d(vp.x() - x * vp.z(), vp.y() - y * vp.z());
    return d.y() < 0 ? Eigen::Vector2d(-d) : d;
  }
  // The image line (a x + b y + c = 0) of the plumb plane at key t.
  Eigen::Vector3d imageLine(double t) const {
    const Eigen::Vector3d u = h + t * s;
    return k_inv_t * (camera_R_level * u.cross(Eigen::Vector3d(0, 0, 1)));
  }
};

std::size_t PlumbLineScanner::arenaBytes(const PlumbScanConfig& config) {
  return sizeof(float) * 2 * config.max_bins + alignof(float) + sizeof(std::uint32_t) * 2 * config.max_bins +
         alignof(std::uint32_t);
}

Status PlumbLineScanner::init(const PlumbScanConfig& config, const Intrinsics& intrinsics, Arena* arena) {
  if (config.max_bins < 16 || config.bin_px <= 0 || config.min_step <= 0 || !intrinsics.isValid())
    return Status::kInvalidArgument;
  config_ = config;
  intrinsics_ = intrinsics;
  score_ = arena->allocate<float>(2 * config.max_bins);
  peaks_ = arena->allocate<std::uint32_t>(2 * config.max_bins);
  if (score_.size() != 2 * config.max_bins || peaks_.size() != 2 * config.max_bins)
    return Status::kCapacityExceeded;
  return Status::kOk;
}

// Each pixel's gradient component across the plumb line through it, in its azimuth bin.
void PlumbLineScanner::accumulate(ConstImageU8 image, const Geometry& g) {
  std::fill(score_.begin(), score_.begin() + 2 * bins_, 0.0f);
  const double a2 = config_.min_alignment * config_.min_alignment;
  const int step = config_.min_step;
  for (int y = 1; y + 1 < image.height; ++y) {
    for (int x = 1; x + 1 < image.width; ++x) {
      const Eigen::Vector2i grad = gradient(image, x, y);
      const int gx = grad.x(), gy = grad.y();
      if (std::abs(gx) < step && std::abs(gy) < step) continue;  // most of a frame is flat
      const Eigen::Vector2d d = g.down(x, y);
      const double across = (gx * d.y() - gy * d.x()) / d.norm();  // > 0: brighter on the right
      if (std::abs(across) < step || across * across < a2 * double(gx * gx + gy * gy)) continue;
      const Eigen::Vector3d p(x, y, 1.0);
      const double den = g.key_den.dot(p);
      if (den <= 0) continue;
      const double bin = (g.key_num.dot(p) / den - g.key_min) / g.bin_width;
      if (bin < 0 || bin >= bins_) continue;
      const float weight = float(std::min(std::abs(across) / step, 4.0));
      score_[std::size_t(bin) + (across > 0 ? 0 : bins_)] += weight;
    }
  }
}

// Local maxima of the three-bin sums above min_score_px, strongest first (bin + polarity x bins_).
int PlumbLineScanner::findPeaks() {
  int count = 0;
  const auto sum3 = [&](std::uint32_t base, std::uint32_t b) {
    return score_[base + b - 1] + score_[base + b] + score_[base + b + 1];
  };
  for (std::uint32_t polarity = 0; polarity < 2; ++polarity) {
    const std::uint32_t base = polarity * bins_;
    for (std::uint32_t b = 3; b + 3 < bins_; ++b) {
      const float v = sum3(base, b);
      if (double(v) < config_.min_score_px) continue;
      bool top = true;
      for (std::uint32_t o = b - 2; o <= b + 2 && top; ++o)
        top = o == b || (o < b ? sum3(base, o) < v : sum3(base, o) <= v);
      if (top) peaks_[std::size_t(count++)] = base + b;
    }
  }
  std::sort(peaks_.begin(), peaks_.begin() + count, [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t ba = a % bins_, bb = b % bins_, pa = a - ba, pb = b - bb;
    return sum3(pa, ba) > sum3(pb, bb);
  });
  return count;
}

// The signed step across the plumb line at pixel (x, y) (> 0: the peak's polarity), 0 when the
// gradient there is not aligned with the line's normal.
double PlumbLineScanner::acrossStep(ConstImageU8 image, const Geometry& g, int x, int y, double sign) const {
  if (x < 1 || x + 1 >= image.width) return 0;
  const Eigen::Vector2i grad = gradient(image, x, y);
  const Eigen::Vector2d d = g.down(x, y);
  const double across = sign * (grad.x() * d.y() - grad.y() * d.x()) / d.norm();
  const double a2 = config_.min_alignment * config_.min_alignment;
  return across * across >= a2 * double(grad.squaredNorm()) ? across : 0;
}

// Where the row's edge is, sub-pixel, within two pixels of x (the peak's line): false when no
// pixel there has the step. The position is measured, not the peak's: the peak's line runs
// through the AHRS vanishing point, and a resection must see the image's own direction.
bool PlumbLineScanner::rowEdge(ConstImageU8 image, const Geometry& g, double x, int y, double sign,
                               double* x_edge) const {
  int best_x = 0;
  double best = 0;
  for (int xi = int(std::floor(x)) - 1; xi <= int(std::floor(x)) + 2; ++xi) {
    const double a = acrossStep(image, g, xi, y, sign);
    if (a > best) {
      best = a;
      best_x = xi;
    }
  }
  if (best < config_.min_step) return false;
  const double l = acrossStep(image, g, best_x - 1, y, sign), r = acrossStep(image, g, best_x + 1, y, sign);
  const double curvature = l - 2 * best + r;
  *x_edge = best_x + (curvature < 0 ? std::clamp(0.5 * (l - r) / curvature, -0.5, 0.5) : 0.0);
  return true;
}

// A run's segment: the total-least-squares line through its rows' edge positions, ends at its
// first and last rows.
bool PlumbLineScanner::emitRun(const Run& run, IVector<LineSegment>* out) const {
  if (run.on < 2 || run.on < kMinRunDensity * (run.last - run.first + 1)) return true;
  const LineFit fit = fitLine(run.moments);
  if (!fit.valid) return true;
  LineSegment s;
  s.p0 = fit.project(run.first_px);
  s.p1 = fit.project(run.last_px);
  if (s.length() < config_.min_length_px) return true;
  s.direction = (s.p1 - s.p0) / s.length();
  s.centroid = fit.centroid;
  s.sigma_px = fit.sigma_px;
  s.support = run.on;
  return out->push_back(s);
}

// Walks each peak's image line row by row for runs with the step of the peak's polarity (within
// two pixels of the line); runs of min_length_px, dense enough, become segments.
Status PlumbLineScanner::walkPeaks(ConstImageU8 image, const Geometry& g, int peaks,
                                   IVector<LineSegment>* out) const {
  const std::size_t start = out->size();
  for (int i = 0; i < peaks && out->size() - start < config_.max_segments; ++i) {
    const std::uint32_t b = peaks_[std::size_t(i)] % bins_, base = peaks_[std::size_t(i)] - b;
    const double w0 = double(score_[base + b - 1]), w1 = double(score_[base + b]),
                 w2 = double(score_[base + b + 1]);
    const double centre = b + 0.5 + (w2 - w0) / std::max(1e-6, w0 + w1 + w2);  // the weights' centroid
    const Eigen::Vector3d line = g.imageLine(g.key_min + centre * g.bin_width);
    if (std::abs(line.x()) < 1e-9) continue;
    const double sign = base == 0 ? 1.0 : -1.0;
    Run run;
    for (int y = 1; y + 1 < image.height; ++y) {
      double x = 0;
      if (rowEdge(image, g, -(line.y() * y + line.z()) / line.x(), y, sign, &x)) {
        if (run.on == 0) {
          run.first = y;
          run.first_px = Eigen::Vector2d(x, y);
        }
        run.last = y;
        run.last_px = Eigen::Vector2d(x, y);
        run.moments.add(std::llround(x * 256.0), std::int64_t(y) * 256);
        ++run.on;
      } else if (run.on > 0 && y - run.last > config_.max_gap_px) {
        if (!emitRun(run, out)) return Status::kCapacityExceeded;
        run = Run();
      }
    }
    if (run.on > 0 && !emitRun(run, out)) return Status::kCapacityExceeded;
  }
  return Status::kOk;
}

Status PlumbLineScanner::scan(ConstImageU8 image, const Camera& camera, const Eigen::Matrix3d& camera_R_level,
                              IVector<LineSegment>* out) {
  if (image.width != intrinsics_.width || image.height != intrinsics_.height) return Status::kInvalidArgument;
  Geometry g;
  g.camera_R_level = camera_R_level;
  const Eigen::Vector3d forward = camera_R_level.transpose().col(2);  // the optical axis in the level frame
  const double horizontal = std::sqrt(forward.x() * forward.x() + forward.y() * forward.y());
  if (horizontal < 0.3) return Status::kInvalidArgument;  // within ~17 deg of straight up or down
  g.h = Eigen::Vector3d(forward.x() / horizontal, forward.y() / horizontal, 0.0);
  g.s = Eigen::Vector3d(-g.h.y(), g.h.x(), 0.0);
  const Intrinsics& k = camera.intrinsics();
  Eigen::Matrix3d k_inv;
  k_inv << 1.0 / k.fx, 0, -k.cx / k.fx, 0, 1.0 / k.fy, -k.cy / k.fy, 0, 0, 1;
  g.k_inv_t = k_inv.transpose();
  g.key_num = g.k_inv_t * (camera_R_level * g.s);
  g.key_den = g.k_inv_t * (camera_R_level * g.h);
  Eigen::Matrix3d kk;
  kk << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  g.vp = kk * (camera_R_level * Eigen::Vector3d::UnitZ());
  // The key's range over the frame (it is monotonic along each row, so the corners bound it).
  double lo = 1e9, hi = -1e9;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(k.width - 1, 0, 1), Eigen::Vector3d(0, k.height - 1, 1),
        Eigen::Vector3d(k.width - 1, k.height - 1, 1)}) {
    const double den = g.key_den.dot(p);
    if (den <= 0) return Status::kInvalidArgument;
    lo = std::min(lo, g.key_num.dot(p) / den);
    hi = std::max(hi, g.key_num.dot(p) / den);
  }
  g.key_min = lo;
  g.bin_width = config_.bin_px / k.fx;
  bins_ = std::min(config_.max_bins, std::uint32_t((hi - lo) / g.bin_width) + 1);
  accumulate(image, g);
  return walkPeaks(image, g, findPeaks(), out);
}

}  // namespace mapfix
