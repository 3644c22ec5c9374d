#pragma once
// Whether a located pose's reported covariance is honest (issue 7): the normalized estimation error
// squared of its camera centre, e^T Cov(C)^-1 e (3 degrees of freedom: near 3 when consistent, far
// above when the covariance is optimistic), and of its rotation about the camera axes, likewise.
#include <string>
#include <vector>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/locate/sweep_pose.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix::locate_eval {

class NeesStats {
 public:
  // Every posed frame of a located outcome that has a covariance (all frames of an all-frames sweep,
  // else the reference frame), against its truth. `points` (Localizer::sweepControlPoints() of that
  // all-frames sweep) splits the rotation's NEES: a frame without a corner has its attitude from its
  // lines, vanishing points and the AHRS prior; one with corners (and every P2P pose) from the fit.
  void add(const io::LocateOutcome& out, const std::vector<Pose>& truth,
           Span<const SweepControlPoint> points = Span<const SweepControlPoint>());
  // "NEES position mean M median D (>7.8: K), rotation mean ... over N poses", then the rotation's of
  // the frames with and without corners.
  std::string summary() const;
  // The last pose added: "NEES position P rotation R; std position S m rotation T deg" (--nees 1).
  std::string last() const;

 private:
  void addPose(const Pose& estimate, const Matrix6d& covariance, const Pose& truth, bool corners);
  std::vector<double> position_, rotation_;
  std::vector<double> rotation_with_corners_, rotation_without_corners_;
  double last_position_std_m_ = 0.0, last_rotation_std_deg_ = 0.0;
};

}  // namespace mapfix::locate_eval
