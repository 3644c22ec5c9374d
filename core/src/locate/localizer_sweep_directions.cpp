// The sweep resection's vanishing-point observations (sweep_pose.hpp, SweepDirectionObservation):
// each frame's image segments along one of the model's dominant horizontal wall directions (the
// database's, LocateDb::wall_azimuth_rad), which fix the frame's pitch where no corner does
// (issue 7, rooms).
#include <algorithm>
#include <cmath>

#include "mapfix/locate/localizer.hpp"

namespace mapfix {

// Each segment of the query, under the hypothesis and its frame's AHRS attitude, is attributed to the
// direction whose vanishing point it points at (angle within the gate), unless another direction or
// the vertical comes within twice the gate: such a segment (near the horizon, where all horizontal
// directions meet, or on a vertical edge) is ambiguous and left out.
std::size_t Localizer::sweepDirections(const LocateQuery& query) {
  if (!config_.sweep_vanishing_points || sweep_directions_.empty() || db_.wall_direction_count == 0) return 0;
  constexpr std::size_t kMax = LocateDb::kMaxWallDirections + 1;
  Eigen::Vector3d dirs[kMax];
  const std::size_t n_dirs = std::min<std::size_t>(db_.wall_direction_count, LocateDb::kMaxWallDirections);
  for (std::size_t d = 0; d < n_dirs; ++d) {
    const double az = db_.wall_azimuth_rad[d];
    dirs[d] = level_R_model_.transpose() * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
  }
  dirs[n_dirs] = level_R_model_.transpose() * Eigen::Vector3d::UnitZ();  // the vertical, to exclude
  const Intrinsics pinhole = query.camera.pinhole();
  const double gate = std::sin(config_.vanishing_gate_rad);
  std::size_t n = 0;
  for (const QuerySegment& s : query.segments) {
    if (n >= sweep_directions_.size()) break;
    if (s.frame >= query.frames.size()) continue;
    SweepDirectionObservation o;
    o.end_px[0] = query.camera.undistortedPixel(s.p0_px);
    o.end_px[1] = query.camera.undistortedPixel(s.p1_px);
    o.frame = s.frame;
    const double half = 0.5 * (o.end_px[1] - o.end_px[0]).norm();
    if (!(2.0 * half >= config_.vanishing_min_segment_px)) continue;
    const Pose pose = best_.pose.cameraTModel(level_R_model_, query.frames[s.frame].camera_R_level);
    // sin of the angle between the segment and the line from its middle to each vanishing point
    double sine[kMax] = {};
    bool defined = true;
    std::size_t best = 0;
    for (std::size_t d = 0; d <= n_dirs; ++d) {
      double r = 0.0;
      defined = defined && vanishingResidual(pinhole, pose.rotation * dirs[d], o, &r);
      sine[d] = std::abs(r) / half;
      if (d < n_dirs && sine[d] < sine[best]) best = d;
    }
    bool clear = defined && sine[best] < gate;
    for (std::size_t d = 0; d <= n_dirs; ++d) clear = clear && (d == best || sine[d] >= 2.0 * gate);
    if (!clear) continue;
    o.direction_model = dirs[best];
    sweep_directions_[n++] = o;
  }
  return n;
}

}  // namespace mapfix
