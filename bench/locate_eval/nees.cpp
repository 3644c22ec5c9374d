#include "nees.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace mapfix::locate_eval {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / double(v.size());
}

// The chi-square 95 % point of 3 degrees of freedom: a consistent covariance exceeds it 1 time in 20.
constexpr double kChi2Of3At95 = 7.815;

int above95(const std::vector<double>& v) {
  return int(std::count_if(v.begin(), v.end(), [](double x) { return x > kChi2Of3At95; }));
}

std::string rotationSummary(const std::vector<double>& v) {
  if (v.empty()) return "none";
  char s[128];
  std::snprintf(s, sizeof s, "mean %.1f median %.1f (> 7.8: %d) over %zu", mean(v), median(v), above95(v), v.size());
  return s;
}

}  // namespace

void NeesStats::addPose(const Pose& estimate, const Matrix6d& covariance, const Pose& truth, bool corners) {
  // Camera centre C = -R^T t: Cov(C) = R^T Cov(dt) R (resection/types.hpp).
  const Eigen::Matrix3d r = estimate.rotation;
  const Eigen::Vector3d e = -(r.transpose() * estimate.translation) + truth.rotation.transpose() * truth.translation;
  const Eigen::Matrix3d cov_c = r.transpose() * covariance.topLeftCorner<3, 3>() * r;
  // The rotation error in the delta's camera axes: R_truth = exp(dw) R_estimate.
  const Eigen::AngleAxisd aa(truth.rotation * r.transpose());
  const Eigen::Vector3d dw = aa.angle() * aa.axis();
  const Eigen::Matrix3d cov_w = covariance.bottomRightCorner<3, 3>();
  last_position_std_m_ = std::sqrt(cov_c.trace());
  last_rotation_std_deg_ = std::sqrt(cov_w.trace()) * 180.0 / 3.14159265358979;
  position_.push_back(e.dot(cov_c.inverse() * e));
  rotation_.push_back(dw.dot(cov_w.inverse() * dw));
  (corners ? rotation_with_corners_ : rotation_without_corners_).push_back(rotation_.back());
}

void NeesStats::add(const io::LocateOutcome& out, const std::vector<Pose>& truth,
                    Span<const SweepControlPoint> points) {
  if (!ok(out.result.status)) return;
  const LocateResult& r = out.result;
  const auto has_corner = [&](std::size_t f) {
    return std::any_of(points.begin(), points.end(), [f](const SweepControlPoint& c) { return c.frame == f; });
  };
  // A one-frame-resection sweep (no frame_poses): only the reference frame is fitted (a P2P, with
  // corners); the others keep their AHRS attitude.
  const bool one_frame = r.frame_poses.empty();
  for (std::size_t f = 0; f < truth.size() && f < out.frame_poses.size(); ++f) {
    if (!r.framePosed(f)) continue;
    const bool corners = one_frame ? f == r.reference_frame : has_corner(f);
    // Without frame covariances (sweep_frame_covariances off) every frame is scored against the
    // reference's, as mapfix-locate's CSV then reports it for each.
    addPose(out.frame_poses[f], r.frame_covariances.empty() ? r.covariance : r.frame_covariances[f], truth[f], corners);
  }
}

std::string NeesStats::summary() const {
  if (position_.empty()) return "NEES: no located pose";  // not a mean of 0 that reads as over-cautious
  char s[256];
  std::snprintf(s, sizeof s,
                "NEES position mean %.1f median %.1f (> 7.8: %d), rotation mean %.1f median %.1f (> 7.8: %d) over %zu "
                "poses",
                mean(position_), median(position_), above95(position_), mean(rotation_), median(rotation_),
                above95(rotation_), position_.size());
  return std::string(s) + "; rotation of frames with corners " + rotationSummary(rotation_with_corners_) + ", without " +
         rotationSummary(rotation_without_corners_);
}

std::string NeesStats::last() const {
  if (position_.empty()) return "NEES: none";
  char s[160];
  std::snprintf(s, sizeof s, "NEES position %.1f rotation %.1f; std position %.4f m rotation %.3f deg", position_.back(),
                rotation_.back(), last_position_std_m_, last_rotation_std_deg_);
  return s;
}

}  // namespace mapfix::locate_eval
