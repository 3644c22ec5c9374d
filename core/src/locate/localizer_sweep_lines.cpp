// The sweep resection's point-to-line observations (sweep_pose.hpp, SweepLineObservation): a
// frame's matched line, kept when the model edge projected under the hypothesis lies on it.
#include <algorithm>
#include <cmath>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/resection/projection.hpp"

namespace mapfix {

// The model edge projected under the hypothesis (the frame's AHRS attitude) onto the image line: its
// middle within end_tolerance (the azimuth the consistency test agreed on), each end within twice
// that (a 1-degree tilt error turns a tall line by more than it moves a corner; measured: seed 3 of
// the synthetic sweep lost a frame's line at 12.02 px against 12).
bool Localizer::addSweepLine(const LocateQuery& query, const QueryLine& ql, const DbLine& ml) {
  if (sweep_line_count_ >= sweep_lines_.size()) return false;
  const Camera& camera = query.camera;
  const Eigen::Vector3d image_line =
      imageLineThrough(camera.undistortedPixel(ql.top_px), camera.undistortedPixel(ql.bottom_px));
  if (image_line.isZero()) return false;
  const Intrinsics pinhole = camera.pinhole();
  const Pose initial = best_.pose.cameraTModel(level_R_model_, query.frames[ql.frame].camera_R_level);
  const Eigen::Vector3d top(ml.top_model[0], ml.top_model[1], ml.top_model[2]);
  const Eigen::Vector3d bottom(ml.bottom_model[0], ml.bottom_model[1], ml.bottom_model[2]);
  const double tolerance_px = config_.end_tolerance * pinhole.fx;
  double d[2] = {0.0, 0.0};
  if (!lineDistanceResidual(pinhole, initial, top, image_line, 1e-6, &d[0], nullptr) ||
      !lineDistanceResidual(pinhole, initial, bottom, image_line, 1e-6, &d[1], nullptr))
    return false;
  if (!(std::abs(d[0] + d[1]) < 2.0 * tolerance_px) ||
      !(std::max(std::abs(d[0]), std::abs(d[1])) < 2.0 * tolerance_px))
    return false;
  sweep_lines_[sweep_line_count_++] = SweepLineObservation{top, bottom, image_line, ql.frame};
  return true;
}

}  // namespace mapfix
