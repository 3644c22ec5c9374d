#pragma once
// Camera trajectories for the simulator: built-in flights over the built-in scenes, and the
// gt.csv format (frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz; camera_T_model, camera x
// right, y down, z forward) both read and written, so a written gt.csv can be replayed.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/sim/random.hpp"

namespace mapfix::io {

struct TrajectoryRow {
  std::int64_t frame = 0;
  Pose camera_T_model;
};

// camera_T_model of a camera at `eye_model` looking at `target_model`, image "up" toward
// `up_model`, then rolled by `roll_rad` about its optical axis (positive: clockwise in the image).
Pose lookAt(const Eigen::Vector3d& eye_model, const Eigen::Vector3d& target_model,
            const Eigen::Vector3d& up_model, double roll_rad = 0.0);

// Built-in flights at `fps` frames per second, smooth (sums of sinusoids whose phases come from
// `seed`) and as a real vehicle moves at 30 fps:
// - campus: an orbit 81.5-86.5 m from the campus centre at 36-42 m altitude, 3.8-7.5 m/s, looking
//   down about 25 degrees toward the near buildings (nearest facade 30-60 m away), with an
//   unstabilized roll of +-4.5 degrees and a pitch wobble of +-1.5 degrees; < 1 degree per frame.
// - corridor: a walk along the corridor from x = 2 m at 0.7-1.3 m/s, eye height 1.55 m with
//   step bob and sway, head yaw +-16 degrees, small pitch and roll; < 1 degree per frame. It
//   reaches the corridor's end after kCorridorWalkMaxS seconds.
constexpr double kCorridorWalkMaxS = 22.0;
std::vector<TrajectoryRow> campusFlight(int frames, double fps = 30.0, std::uint64_t seed = 1);
std::vector<TrajectoryRow> corridorWalk(int frames, double fps = 30.0, std::uint64_t seed = 1);
// How many frames a built-in flight has room for at `fps` (0 for an unknown scene).
int builtInFlightMaxFrames(const std::string& scene, double fps);
// By scene name ("campus", "corridor"); empty for another name, fps <= 0 or too many frames.
std::vector<TrajectoryRow> builtInFlight(const std::string& scene, int frames, double fps = 30.0,
                                         std::uint64_t seed = 1);

// The simulated AHRS (mapfix-sim's ahrs.csv, the node's simulator camera): ZYX Euler angles of the
// camera's forward-right-down frame in the model's level frame, plus an error of sigma_deg per
// angle that is, as in a real AHRS, mostly a slowly wandering bias (first-order Gauss-Markov,
// 5 s correlation time, 99 % of the variance) with 0.1 sigma of frame-to-frame jitter (white noise
// of a degree per frame would be a broken sensor), and a constant yaw offset. One call per frame,
// in order; no allocation.
class SimAhrs {
 public:
  SimAhrs(std::uint64_t seed, double fps, double sigma_deg, double yaw_offset_deg);
  RollPitchYaw next(const Eigen::Matrix3d& camera_R_model, UpAxis up);

 private:
  SimRandom random_;
  double a_, bias_sigma_deg_, white_sigma_deg_, yaw_offset_deg_;
  double bias_deg_[3];
};

// Reads gt.csv rows with mapfix-eval's ground-truth reader (eval.hpp: header line required,
// columns by name, '#' comments and blank lines skipped, rotations within 1e-3 of orthonormal,
// re-orthonormalized here). On failure returns false with "FILE:LINE: what is wrong" in *error.
bool readTrajectoryCsv(const std::string& path, std::vector<TrajectoryRow>* rows, std::string* error);
bool parseTrajectoryCsv(const std::string& text, const std::string& name, std::vector<TrajectoryRow>* rows,
                        std::string* error);
// The gt.csv text (with header), 12 significant digits.
std::string formatTrajectoryCsv(const std::vector<TrajectoryRow>& rows);

}  // namespace mapfix::io
