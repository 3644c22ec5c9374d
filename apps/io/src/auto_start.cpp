#include "mapfix/io/auto_start.hpp"

#include "mapfix/track/tracker.hpp"

namespace mapfix::io {

bool AutoStart::init(const std::string& db_path, const Intrinsics& intrinsics, std::string* error) {
  if (!loadLocateDb(db_path, &db_, error)) return false;
  frames_.reserve(1);
  ahrs_.reserve(1);
  return locator_.init(db_.db, intrinsics, LocateFramesOptions(), error);
}

bool AutoStart::locate(ConstImageU8 image, const RollPitchYaw& ahrs, Pose* camera_T_model, Matrix6d* covariance,
                       std::string* error) {
  frames_.assign(1, image);
  ahrs_.assign(1, ahrs);
  ++attempts_;
  // Single frames are perspective queries: the conventional table (the enhanced one is for sweeps).
  if (!locator_.locate(frames_, ahrs_, LocateMethod::kConventional, &outcome_, error)) return false;
  if (!ok(outcome_.result.status) || outcome_.frame_poses.empty()) return false;
  ++located_;
  *camera_T_model = outcome_.frame_poses.front();
  // The localizer reports the resection's (dt, dw); the tracker's filter takes (rotation, translation).
  *covariance = resectionToEkfCovariance(*camera_T_model, outcome_.result.covariance);
  return true;
}

}  // namespace mapfix::io
