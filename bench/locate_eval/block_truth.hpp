#pragma once
// Debug diagnostics of the block evaluation (MAPFIX_LOCATE_DEBUG).
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix::locate_eval {

struct TruthConsistency {
  int views = 0;         // facade views within the radius of the true camera centre
  int expected = 0;      // their model lines (each edge once) inside the query image under the truth
  int found = 0;         // of those, landing on a query line of the same class within the tolerance
  int far_expected = 0;  // expected lines more than 30 m away horizontally
};

// The viewpoint-consistency count of a single frame under its true level pose (as
// Localizer::consistency counts it for a hypothesis, without the one-to-one use of query lines):
// over the facade views within radius_m of the true centre, or (only_view >= 0) that view alone.
TruthConsistency truthConsistency(const LocateDb& db, const LocateQuery& query, const LevelPose& truth,
                                  const Eigen::Matrix3d& level_R_model, double radius_m, double tolerance,
                                  int only_view = -1);
// The facade view whose lines the truth finds most of at `tolerance` (the right hypothesis's view).
TruthConsistency bestTruthView(const LocateDb& db, const LocateQuery& query, const LevelPose& truth,
                               const Eigen::Matrix3d& level_R_model, double tolerance, int* view);

// Where a sweep hypothesis's consistent lines lie (MAPFIX_LOCATE_DEBUG): the lines of panorama
// `view` in front under `pose`, and those with a query line of their class on them within
// `tolerance` (no one-to-one use of query lines), split by the street side of the model edge
// (north: facade at y = 0, south: y = -28) with the x range of the consistent ones, and per 45-deg
// bin of model azimuth around the hypothesis centre.
struct SweepLineSpread {
  int expected = 0, found = 0;
  int north_found = 0, south_found = 0;
  double north_x[2] = {1e9, -1e9}, south_x[2] = {1e9, -1e9};
  int bin_expected[8] = {}, bin_found[8] = {};
};
SweepLineSpread sweepLineSpread(const LocateDb& db, const LocateQuery& query, const LevelPose& pose,
                                std::uint32_t view, const Eigen::Matrix3d& level_R_model, double tolerance);
void printSweepLineSpread(const char* label, const SweepLineSpread& s);

}  // namespace mapfix::locate_eval
