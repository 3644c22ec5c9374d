#pragma once
// Shared by the evaluation's parts.
#include <random>
#include <string>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix::locate_eval {

// The AHRS a drone would report for a true pose: roll and pitch with noise_deg (normal), yaw with
// a constant offset (unknown to the localizer) plus the same noise.
RollPitchYaw simulatedAhrs(const Pose& camera_T_model, UpAxis up, double noise_deg, double yaw_offset_rad,
                           std::mt19937_64* rng);

int runCastle(int argc, char** argv);
int runRooms(int argc, char** argv);

}  // namespace mapfix::locate_eval
