#pragma once
// Whether a located pose's reported covariance is honest (issue 7): the normalized estimation error
// squared of its camera centre, e^T Cov(C)^-1 e (3 degrees of freedom: near 3 when consistent, far
// above when the covariance is optimistic), and of its rotation about the camera axes, likewise.
#include <string>
#include <vector>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix::locate_eval {

class NeesStats {
 public:
  // Every posed frame of a located outcome that has a covariance (all frames of an all-frames sweep,
  // else the reference frame), against its truth.
  void add(const io::LocateOutcome& out, const std::vector<Pose>& truth);
  // "NEES position mean M median D (>7.8: K), rotation mean ... over N poses".
  std::string summary() const;

 private:
  void addPose(const Pose& estimate, const Matrix6d& covariance, const Pose& truth);
  std::vector<double> position_, rotation_;
};

}  // namespace mapfix::locate_eval
