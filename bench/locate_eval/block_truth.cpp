// MAPFIX_LOCATE_DEBUG diagnostics of the block's single frames: what the viewpoint-consistency test
// would count under the TRUE pose (how many of the expected model lines a right hypothesis finds),
// so a refusal can be told apart from a voting failure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "block_truth.hpp"

namespace mapfix::locate_eval {

namespace {

Eigen::Vector3d vec3(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

constexpr double kPi = 3.14159265358979323846;

double wrapPi(double a) { return std::remainder(a, 2 * kPi); }

// Some query line of the same class lands on the model line: midpoints within tolerance in x (a
// panorama's azimuth wrapped), half the shorter height overlapping.
bool found(const LocateQuery& query, const HashLine& m, std::uint32_t side, double tolerance) {
  for (const QueryLine& q : query.lines) {
    if (std::uint32_t(q.side) != side) continue;
    const double top = std::max(m.top.y(), q.top_view.y()), bottom = std::min(m.bottom.y(), q.bottom_view.y());
    const double shorter = std::min(m.bottom.y() - m.top.y(), q.bottom_view.y() - q.top_view.y());
    double dx = m.mid().x() - 0.5 * (q.top_view.x() + q.bottom_view.x());
    if (query.kind == ViewKind::kPanorama) dx = wrapPi(dx);
    if (std::abs(dx) < tolerance && shorter > 0 && bottom - top >= 0.5 * shorter) return true;
  }
  return false;
}

}  // namespace

TruthConsistency truthConsistency(const LocateDb& db, const LocateQuery& query, const LevelPose& truth,
                                  const Eigen::Matrix3d& level_R_model, double radius_m, double tolerance,
                                  int only_view) {
  TruthConsistency c;
  const Eigen::Vector3d centre = truth.centreModel(level_R_model);
  std::vector<char> seen;
  for (std::uint32_t w = 0; w < db.views.size(); ++w) {
    const DbView& v = db.views[w];
    if (v.kind != std::uint32_t(ViewKind::kPerspective)) continue;
    if (only_view >= 0 && int(w) != only_view) continue;
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R(i, j) = v.camera_T_model[4 * i + j];
      t[i] = v.camera_T_model[4 * i + 3];
    }
    if (only_view < 0 && (-(R.transpose() * t) - centre).norm() >= radius_m) continue;
    ++c.views;
    for (const DbLine& ml : db.viewLines(w)) {
      const std::size_t key = std::size_t(ml.edge) * 2 + (ml.side & 1u);
      if (key >= seen.size()) seen.resize(key + 1, 0);
      if (seen[key]) continue;
      seen[key] = 1;
      const Eigen::Vector3d top = truth.toQuery(level_R_model, vec3(ml.top_model));
      const Eigen::Vector3d bottom = truth.toQuery(level_R_model, vec3(ml.bottom_model));
      if (!inFront(ViewKind::kPerspective, top) || !inFront(ViewKind::kPerspective, bottom)) continue;
      if (!insideOneFrame(query, top, bottom)) continue;
      ++c.expected;
      HashLine m;
      m.top = viewCoordinates(ViewKind::kPerspective, top);
      m.bottom = viewCoordinates(ViewKind::kPerspective, bottom);
      if (found(query, m, ml.side, tolerance)) ++c.found;
      if (std::hypot(top.x(), top.y()) > 30.0) ++c.far_expected;
    }
  }
  return c;
}

TruthConsistency bestTruthView(const LocateDb& db, const LocateQuery& query, const LevelPose& truth,
                               const Eigen::Matrix3d& level_R_model, double tolerance, int* view) {
  TruthConsistency best;
  *view = -1;
  for (std::uint32_t w = 0; w < db.views.size(); ++w) {
    const TruthConsistency c = truthConsistency(db, query, truth, level_R_model, 0, tolerance, int(w));
    if (c.views > 0 && (*view < 0 || c.found > best.found)) {
      best = c;
      *view = int(w);
    }
  }
  return best;
}

SweepLineSpread sweepLineSpread(const LocateDb& db, const LocateQuery& query, const LevelPose& pose,
                                std::uint32_t view, const Eigen::Matrix3d& level_R_model, double tolerance) {
  SweepLineSpread s;
  const Eigen::Vector3d centre = pose.centreModel(level_R_model);
  for (const DbLine& ml : db.viewLines(view)) {
    const Eigen::Vector3d top = pose.toQuery(level_R_model, vec3(ml.top_model));
    const Eigen::Vector3d bottom = pose.toQuery(level_R_model, vec3(ml.bottom_model));
    if (!inFront(ViewKind::kPanorama, top) || !inFront(ViewKind::kPanorama, bottom)) continue;
    HashLine m;
    m.top = viewCoordinates(ViewKind::kPanorama, top);
    m.bottom = viewCoordinates(ViewKind::kPanorama, bottom);
    m.bottom.x() = m.top.x() + wrapPi(m.bottom.x() - m.top.x());
    const double azimuth = std::atan2(ml.top_model[1] - centre.y(), ml.top_model[0] - centre.x());
    const int bin = std::min(7, int((azimuth + kPi) / (kPi / 4)));
    ++s.expected;
    ++s.bin_expected[bin];
    if (!found(query, m, ml.side, tolerance)) continue;
    ++s.found;
    ++s.bin_found[bin];
    const bool north = ml.top_model[1] > -14.0;
    double* x = north ? s.north_x : s.south_x;
    x[0] = std::min(x[0], ml.top_model[0]);
    x[1] = std::max(x[1], ml.top_model[0]);
    ++(north ? s.north_found : s.south_found);
  }
  return s;
}

void printSweepLineSpread(const char* label, const SweepLineSpread& s) {
  std::printf("    %s: found %d of %d; north %d (x %.0f..%.0f), south %d (x %.0f..%.0f); per 45 deg"
              " from -180:",
              label, s.found, s.expected, s.north_found, s.north_x[0], s.north_x[1], s.south_found,
              s.south_x[0], s.south_x[1]);
  for (int b = 0; b < 8; ++b) std::printf(" %d/%d", s.bin_found[b], s.bin_expected[b]);
  std::printf("\n");
}

}  // namespace mapfix::locate_eval
