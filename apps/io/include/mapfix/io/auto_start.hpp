#pragma once
// mapfix-track --init auto and mapfix-node: the absolute localizer (docs/LOCALIZATION.md) gives
// the tracker its first pose, and a new one whenever the tracker reports `lost`. One frame at a
// time, with that frame's AHRS roll and pitch as gravity (the localizer's vertical lines need it),
// so an AHRS is required.
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"

namespace mapfix::io {

class AutoStart {
 public:
  // Loads the database and sizes the localizer for frames of intrinsics' width and height.
  bool init(const std::string& db_path, const Intrinsics& intrinsics, std::string* error);
  // true with *camera_T_model and its covariance (the tracker's order: rotation, translation) when it is
  // located; false when it is rejected (the reason is lastReason()) or on an error (*error set).
  bool locate(ConstImageU8 image, const RollPitchYaw& ahrs, Pose* camera_T_model, Matrix6d* covariance,
              std::string* error);
  const char* lastReason() const { return outcome_.result.reason; }
  int attempts() const { return attempts_; }
  int located() const { return located_; }

 private:
  LoadedLocateDb db_;
  FrameLocator locator_;
  std::vector<ConstImageU8> frames_;
  std::vector<RollPitchYaw> ahrs_;
  LocateOutcome outcome_;
  int attempts_ = 0, located_ = 0;
};

}  // namespace mapfix::io
