#pragma once
// Camera trajectories for the simulator: built-in flights over the built-in scenes, and the
// gt.csv format (frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz; camera_T_model, camera x
// right, y down, z forward) both read and written, so a written gt.csv can be replayed.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapfix/geometry/pose.hpp"

namespace mapfix::io {

struct TrajectoryRow {
  std::int64_t frame = 0;
  Pose camera_T_model;
};

// camera_T_model of a camera at `eye_model` looking at `target_model`, image "up" toward
// `up_model`, then rolled by `roll_rad` about its optical axis (positive: clockwise in the image).
Pose lookAt(const Eigen::Vector3d& eye_model, const Eigen::Vector3d& target_model, const Eigen::Vector3d& up_model,
            double roll_rad = 0.0);

// Outdoor: a 120 degree arc 63-69 m from the campus centre at 37-43 m altitude, aimed at points
// 45-52 m away among the near buildings (looking down 25-55 degrees; no building closer than
// 22 m), with unstabilized roll (up to +-9 degrees) and pitch wobble. Indoor: a walk along the corridor at eye height with head yaw, sway and small roll.
std::vector<TrajectoryRow> campusFlight(int frames);
std::vector<TrajectoryRow> corridorWalk(int frames);
// By scene name ("campus", "corridor"); empty for another name.
std::vector<TrajectoryRow> builtInFlight(const std::string& scene, int frames);

// Reads gt.csv rows (header line optional; '#' comments and blank lines skipped; the rotation is
// re-orthonormalized only if it is within 1e-6 of a rotation, otherwise it is an error). On
// failure returns false with "FILE:LINE: what is wrong" in *error.
bool readTrajectoryCsv(const std::string& path, std::vector<TrajectoryRow>* rows, std::string* error);
bool parseTrajectoryCsv(const std::string& text, const std::string& name, std::vector<TrajectoryRow>* rows,
                        std::string* error);
// The gt.csv text (with header), 12 significant digits.
std::string formatTrajectoryCsv(const std::vector<TrajectoryRow>& rows);

}  // namespace mapfix::io
