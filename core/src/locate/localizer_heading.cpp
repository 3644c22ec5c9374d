// Localizer::withinHeadingWindow (LocalizerConfig::heading_window_rad): a compass narrows the
// hypotheses to the poses that face where it says.
#include <cmath>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/locate/localizer.hpp"

namespace mapfix {

bool Localizer::withinHeadingWindow(const LocateQuery& query, const LevelPose& pose) const {
  if (!(config_.heading_window_rad > 0) || !query.heading_known || query.frames.empty()) return true;
  const Pose camera_T_model = pose.cameraTModel(level_R_model_, query.frames[0].camera_R_level);
  // The model's level frame, not the query's: the compass measures the heading against north.
  const double yaw = ahrsFromCameraRLevel(camera_T_model.rotation * level_R_model_.transpose()).yaw_rad;
  return std::abs(std::remainder(yaw - query.heading_rad, kTwoPi)) <= config_.heading_window_rad;
}

}  // namespace mapfix
