// Castle-simu's per-frame funnel (castle_funnel.hpp): every stage is judged in pixels under the
// true pose, not the AHRS level frame, so that the AHRS tilt error is the localizer's to carry,
// not the label's.
#include "castle_funnel.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace mapfix::locate_eval {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979;
// A hypothesis at the true place: the 2 cm / 2 deg of a right pose, loosened for a level pose
// before its resection (the AHRS tilt, ~1 deg, is in its rotation).
constexpr double kTruePlaceM = 0.05, kTruePlaceDeg = 5.0;

struct ProjectedLine {
  Eigen::Vector2d top, bottom;
  bool inside = false;
};

ProjectedLine projectLine(const Camera& camera, const Pose& truth, const DbLine& l) {
  ProjectedLine p;
  const Eigen::Vector3d top(l.top_model[0], l.top_model[1], l.top_model[2]);
  const Eigen::Vector3d bottom(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2]);
  if (!camera.project(truth.apply(top), &p.top, 1e-6) || !camera.project(truth.apply(bottom), &p.bottom, 1e-6))
    return p;
  const Intrinsics& k = camera.intrinsics();
  auto in = [&](const Eigen::Vector2d& uv) {
    return uv.x() >= 0 && uv.y() >= 0 && uv.x() <= k.width - 1 && uv.y() <= k.height - 1;
  };
  p.inside = in(p.top) && in(p.bottom);
  return p;
}

// The query line on the projected model line: midpoints within tol_px across, heights overlapping
// by half the shorter (the consistency test's min_overlap).
bool onLine(const QueryLine& q, const ProjectedLine& p, double tol_px) {
  if (std::abs(0.5 * (q.top_px.x() + q.bottom_px.x()) - 0.5 * (p.top.x() + p.bottom.x())) >= tol_px) return false;
  const double top = std::max(q.top_px.y(), p.top.y()), bottom = std::min(q.bottom_px.y(), p.bottom.y());
  const double shorter = std::min(q.bottom_px.y() - q.top_px.y(), p.bottom.y() - p.top.y());
  return shorter > 0 && (bottom - top) / shorter >= 0.5;
}

bool trueMatch(const Camera& camera, const Pose& truth, const QueryLine& q, const DbLine& l, double tol_px) {
  return std::uint32_t(q.side) == l.side && onLine(q, projectLine(camera, truth, l), tol_px);
}

Eigen::Vector3d viewCentre(const DbView& v) {
  const double* p = v.camera_T_model;
  Eigen::Matrix3d R;
  R << p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10];
  return -(R.transpose() * Eigen::Vector3d(p[3], p[7], p[11]));
}

// The consistency test's count under the truth for hypothesis view `view`: its lines and those of
// the views within radius_m of the true centre, each edge once, those inside the image expected;
// each takes the nearest unused query line of its class.
std::uint32_t truthSupport(const LocateQuery& query, const LocateDb& db, const Pose& truth, std::uint32_t view,
                           double radius_m, double tol_px) {
  const Eigen::Vector3d centre = -(truth.rotation.transpose() * truth.translation);
  std::vector<std::uint8_t> used(query.lines.size(), 0);
  std::vector<std::uint64_t> edges;
  std::uint32_t count = 0;
  for (std::uint32_t k = 0; k < db.views.size(); ++k) {
    const std::uint32_t w = k == 0 ? view : (k == view ? 0 : k);
    if (w != view && !(radius_m > 0 && (viewCentre(db.views[w]) - centre).norm() < radius_m)) continue;
    const DbView& v = db.views[w];
    for (std::uint32_t i = v.first_line; i < v.first_line + v.line_count; ++i) {
      const DbLine& l = db.lines[i];
      const std::uint64_t key = std::uint64_t(l.edge) * 2 + (l.side & 1u);
      if (std::find(edges.begin(), edges.end(), key) != edges.end()) continue;
      edges.push_back(key);
      const ProjectedLine p = projectLine(query.camera, truth, l);
      if (!p.inside) continue;
      std::int32_t found = -1;
      double found_dx = tol_px;
      for (std::size_t r = 0; r < query.lines.size(); ++r) {
        const QueryLine& q = query.lines[r];
        if (used[r] != 0 || std::uint32_t(q.side) != l.side || !onLine(q, p, tol_px)) continue;
        const double dx = std::abs(0.5 * (q.top_px.x() + q.bottom_px.x()) - 0.5 * (p.top.x() + p.bottom.x()));
        if (dx < found_dx) {
          found = std::int32_t(r);
          found_dx = dx;
        }
      }
      if (found < 0) continue;
      used[std::size_t(found)] = 1;
      ++count;
    }
  }
  return count;
}

bool atTruePlace(const Pose& pose, const Pose& truth, double* metres, double* degrees) {
  *metres = positionError(pose, truth);
  *degrees = rotationErrorRad(pose, truth) * kRadToDeg;
  return *metres <= kTruePlaceM && *degrees <= kTruePlaceDeg;
}

}  // namespace

const char* castleLossName(CastleLoss loss) {
  switch (loss) {
    case CastleLoss::kRight: return "right";
    case CastleLoss::kWrong: return "wrong";
    case CastleLoss::kNoTrueCandidate: return "no-true-basis";
    case CastleLoss::kNoTrueHypothesis: return "no-true-hypothesis";
    case CastleLoss::kRival: return "rival";
    case CastleLoss::kRefused: return "refused";
  }
  return "?";
}

CastleFrameFunnel castleFunnel(const io::FrameLocator& locator, const LocateDb& db, const io::LocateOutcome& out,
                               const Pose& truth, bool within) {
  const LocateQuery& query = locator.query();
  const LocalizerConfig& config = locator.localizer().config();
  const Eigen::Matrix3d& level_R_model = locator.localizer().levelRModel();
  const double fx = query.camera.intrinsics().fx;
  const double match_px = config.match_tolerance * fx, refined_px = config.refined_tolerance * fx;
  const LocateResult& r = out.result;
  CastleFrameFunnel f;
  for (const QueryLine& q : query.lines) {
    bool any = false;
    for (const DbLine& l : db.lines) any = any || trueMatch(query.camera, truth, q, l, match_px);
    f.true_lines += any ? 1u : 0u;
  }
  const double radius_m = locator.localizer().verifyRadius(ViewKind::kPerspective);
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    const std::uint32_t s = truthSupport(query, db, truth, v, radius_m, refined_px);
    if (s > f.support) {
      f.support = s;
      f.support_view = v;
    }
  }
  std::vector<std::vector<std::uint32_t>> true_queries(db.views.size());
  for (const LineCorrespondence& c : r.candidates) {
    if (!trueMatch(query.camera, truth, query.lines[c.query], db.lines[c.line], match_px)) continue;
    ++f.true_candidates;
    std::vector<std::uint32_t>& qs = true_queries[db.viewOfLine(c.line)];
    if (std::find(qs.begin(), qs.end(), c.query) == qs.end()) qs.push_back(c.query);
  }
  for (const std::vector<std::uint32_t>& qs : true_queries) f.candidate_views += qs.size() >= 2 ? 1u : 0u;
  bool true_hypothesis = false;
  for (const ViewEvidence& e : r.verified) {
    double m = 0, d = 0;
    const bool at = atTruePlace(e.pose.cameraTModel(level_R_model, query.frames[0].camera_R_level), truth, &m, &d);
    true_hypothesis = true_hypothesis || at;
    if (f.nearest_m < 0 || m < f.nearest_m) {
      f.nearest_m = m;
      f.nearest_deg = d;
    }
  }
  const Eigen::Matrix3d& camera_R_level = query.frames[0].camera_R_level;
  const bool best_true = !r.verified.empty() &&
                         atTruePlace(r.level_pose.cameraTModel(level_R_model, camera_R_level), truth, &f.best_m,
                                     &f.best_deg);
  if (r.runner_up > 0)
    (void)atTruePlace(r.runner_up_pose.cameraTModel(level_R_model, camera_R_level), truth, &f.rival_m, &f.rival_deg);
  if (ok(r.status))
    f.loss = within ? CastleLoss::kRight : CastleLoss::kWrong;
  else if (f.candidate_views == 0)
    f.loss = CastleLoss::kNoTrueCandidate;
  else if (!true_hypothesis)
    f.loss = CastleLoss::kNoTrueHypothesis;
  else if (!best_true)
    f.loss = CastleLoss::kRival;
  else
    f.loss = CastleLoss::kRefused;
  return f;
}

}  // namespace mapfix::locate_eval
