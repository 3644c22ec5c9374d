#pragma once
// MAPFIX_LOCATE_DEBUG: what each control point of a sweep's all-frames resection is, against the
// block's truth (issue 7, session 9): the right model corner, the right line's wrong end, a
// neighbouring pilaster, the twin facade, another building, or clutter (no model edge there).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/locate/locate_db.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/sweep_pose.hpp"

namespace mapfix::locate_eval {

// A vertical model edge of the true block (building corner or pilaster edge).
struct TrueEdge {
  Eigen::Vector3d bottom, top;
  int building = -1;
  int twin = -1;         // the identical building, or -1
  double along = 0.0;    // position along its facade from the building's x0 (the twins' common frame)
};

// kSamePilaster: another edge of the matched edge's pilaster (or building corner), <= 0.75 m away;
// kPilaster: an edge of another pilaster of the same building (the facade's period).
enum class CornerClass {
  kRight, kEndOutside, kEndInside, kSamePilaster, kPilaster, kTwin, kOther, kClutter, kUnmapped, kCount
};
const char* cornerClassName(CornerClass c);

struct CornerVerdict {
  CornerClass kind = CornerClass::kUnmapped;
  double px = 0.0;  // image distance of the point from the true image of its model corner
  double m = 0.0;   // distance of that true corner from the point's ray under the truth
  double pilaster_gap_m = 0.0;  // kPilaster: horizontal distance between the two edges
  std::uint32_t frame = 0;
  bool top = false;             // the model corner is its edge's top end
  int building = -1;            // the matched model corner's building (the map's, no truth)
};

// The index of the vertex nearest to p (-1: none) and its distance.
int nearestVertex(const std::vector<Eigen::Vector3d>& vertices, const Eigen::Vector3d& p, double* distance);

// `map_vertices` / `true_vertices`: the database's (perturbed) mesh and the true one, index for index.
CornerVerdict classifyCorner(const SweepControlPoint& c, const Camera& camera, const Pose& truth_camera_T_model,
                             const std::vector<TrueEdge>& edges, const std::vector<Eigen::Vector3d>& map_vertices,
                             const std::vector<Eigen::Vector3d>& true_vertices);

// Prints one line per sweep: the count of each class and the wrong ones' px / m (median, max);
// with `detail` one line per point.
void printCornerClasses(const char* label, const std::vector<CornerVerdict>& v, bool detail);

// A truth-free score of a sweep's poses: of its frame lines' corner ends (frames with a pose),
// how many lie within `px` of a model corner of `view` (any edge) under `poses` (camera_T_model per
// frame; posed[f] == 0: skipped).
struct CornerHits {
  int ends = 0, hits = 0;
};
CornerHits cornerHits(const LocateDb& db, std::uint32_t view, Span<const QueryLine> frame_lines, const Camera& camera,
                      const std::vector<Pose>& poses, const std::vector<char>& posed, double px);

}  // namespace mapfix::locate_eval
