#pragma once
// MAPFIX_LOCATE_DEBUG (issue 7, session 10): how far the map's error alone puts a located sweep. Each of
// its control points keeps the database's (perturbed) corner but is observed exactly where the true
// corner projects under the frame's true pose; the all-frames resection of those points alone (no
// lines, no vanishing points) is then the pose a perfect matcher with these corners would get.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/locate/locate_types.hpp"
#include "mapfix/locate/sweep_pose.hpp"

namespace mapfix::locate_eval {

struct MapImpliedError {
  bool solved = false;
  std::size_t points = 0;         // control points mapped to a true corner in front of their frame
  double worst_frame_m = 0.0;     // largest camera-centre error over the posed frames
  double centre_m = 0.0;          // of the level pose's centre (one per sweep)
  double horizontal_m = 0.0;      // its horizontal part (the block's target is about the street)
  // The centre's standard deviation (sqrt of the trace; horizontal part) when each building's corners
  // share one shift of map_sigma_m per axis, independent between buildings (how io::perturbMesh makes
  // the map, less its turns and plane offsets): finite differences of the same resection.
  double building_std_m = 0.0, building_std_horizontal_m = 0.0;
  int buildings = 0;
};

// `posed[f]` == 0: frame f is left out of the worst-frame error (it has no pose in the result).
MapImpliedError mapImpliedError(Span<const SweepControlPoint> points, const Camera& camera,
                                Span<const QueryFrame> frames, const Eigen::Matrix3d& level_R_model,
                                const std::vector<Pose>& truth, const std::vector<char>& posed,
                                const std::vector<Eigen::Vector3d>& map_vertices,
                                const std::vector<Eigen::Vector3d>& true_vertices,
                                const std::vector<std::uint32_t>& vertex_group, double map_sigma_m);

// The position standard deviation of a frame's reported covariance (sqrt of the trace of the camera
// centre's 3x3), the number --covariance-map-sigma puts the map's error into.
double centreStd(const Pose& camera_T_model, const Matrix6d& covariance);

}  // namespace mapfix::locate_eval
