// LocalizerConfig::guided_matches: the query's line matches under the verified hypothesis
// (docs/LOCALIZATION.md section 7 "Rooms", session 9). The rooms' match funnel showed the hashing
// candidates lose most true matches at the similarity and row/column tests, while the chosen
// view, under its pose, has a model line for many more of the query's lines: matching every query
// line against that view's lines reports those, with far fewer false matches than the candidates.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "localizer_nearby.hpp"
#include "mapfix/locate/localizer.hpp"

namespace mapfix {

namespace {

constexpr std::uint32_t kNoLine = 0xFFFFFFFFu;

double wrapAzimuth(double a) { return std::remainder(a, kTwoPi); }

Eigen::Vector3d point(const double (&p)[3]) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// Vertical overlap of two lines over the shorter one (the consistency test's min_overlap measure).
double verticalOverlap(const HashLine& a, const HashLine& b) {
  const double top = std::max(a.top.y(), b.top.y()), bottom = std::min(a.bottom.y(), b.bottom.y());
  const double shorter = std::min(a.bottom.y() - a.top.y(), b.bottom.y() - b.top.y());
  return shorter > 0 ? (bottom - top) / shorter : 0.0;
}

// The pose moved by (yaw, x, y) of its camera centre in the level frame (the height stays).
LevelPose moved(const LevelPose& pose, const Eigen::Vector3d& step) {
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d centre = Rz.transpose() * pose.t + Eigen::Vector3d(step.y(), step.z(), 0.0);
  LevelPose out;
  out.yaw_rad = pose.yaw_rad + step.x();
  out.t = Eigen::AngleAxisd(out.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * centre;
  return out;
}

double modelAzimuth(const LevelPose& pose, const Eigen::Matrix3d& level_R_model, const DbLine& line) {
  const Eigen::Vector3d mid = 0.5 * (pose.toQuery(level_R_model, point(line.top_model)) +
                                     pose.toQuery(level_R_model, point(line.bottom_model)));
  return std::atan2(mid.y(), mid.x());
}

}  // namespace

// Gauss-Newton on the matches' azimuth residuals over yaw and the centre's level x, y: the
// hypothesis comes from two lines and a few refits, and a degree or a few centimetres off it puts
// a near wall's lines beyond the tolerance (rooms: most of the chosen view's lost true matches are
// 0.012-0.035 rad off under it, under 0.012 under the true pose). Panorama queries only (their
// view x is the azimuth).
bool Localizer::refitAzimuths(const LocateQuery& query, Span<const LineCorrespondence> matches,
                              LevelPose* pose) const {
  if (query.kind != ViewKind::kPanorama || matches.size() < 4) return false;
  LevelPose current = *pose;
  constexpr double kStep = 1e-6;
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const LineCorrespondence& m : matches) {
      const DbLine& line = db_.lines[m.line];
      const double observed = hash_lines_[m.query].mid().x();
      const double r = wrapAzimuth(modelAzimuth(current, level_R_model_, line) - observed);
      Eigen::Vector3d J;
      for (int k = 0; k < 3; ++k) {
        const LevelPose p = moved(current, kStep * Eigen::Vector3d::Unit(k));
        J[k] = (wrapAzimuth(modelAzimuth(p, level_R_model_, line) - observed) - r) / kStep;
      }
      JtJ += J * J.transpose();
      Jtr += J * r;
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(JtJ);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
    const Eigen::Vector3d step = -ldlt.solve(Jtr);
    if (!step.allFinite()) return false;
    current = moved(current, step);
    if (step.norm() < 1e-7) break;
  }
  *pose = current;
  return true;
}

// Each query line's nearest model line of its class in azimuth under `pose`, within the refined
// tolerance and overlapping by min_overlap, among the chosen view's lines and those of the views
// within the verification radius (each model edge once); writes guided_, returns the count.
std::size_t Localizer::guidedPass(const LocateQuery& query, const LevelPose& pose, bool record) {
  const std::size_t nq = std::min(query.lines.size(), guided_.size());
  const double tolerance = scaled(query, config_.refined_tolerance);
  for (std::size_t r = 0; r < nq; ++r) guided_[r] = LineCorrespondence{std::uint32_t(r), kNoLine, 0.0f};
  forEachNearbyLine(
      query, best_.view, pose,
      [&](std::uint32_t line, const DbLine& ml, const Eigen::Vector3d& top, const Eigen::Vector3d& bottom) {
        HashLine m;
        m.top = viewCoordinates(query.kind, top);
        m.bottom = viewCoordinates(query.kind, bottom);
        if (query.kind == ViewKind::kPanorama)
          m.bottom.x() = m.top.x() + wrapAzimuth(m.bottom.x() - m.top.x());
        const double line_tolerance = lineTolerance(query.kind, tolerance, top, bottom);
        for (std::size_t r = 0; r < nq; ++r) {
          const HashLine& ql = hash_lines_[r];
          if (std::uint32_t(ql.side) != ml.side) continue;
          double dx = m.mid().x() - ql.mid().x();
          if (query.kind == ViewKind::kPanorama) dx = wrapAzimuth(dx);
          LineCorrespondence& g = guided_[r];
          const bool nearer =
              g.line == kNoLine ? std::abs(dx) < line_tolerance : std::abs(dx) < double(g.score);
          if (nearer && verticalOverlap(m, ql) >= config_.min_overlap)
            g = LineCorrespondence{g.query, line, float(std::abs(dx))};
        }
      });
  std::size_t count = 0;
  for (std::size_t r = 0; r < nq; ++r) {
    if (guided_[r].line == kNoLine) continue;
    if (record) guided_[count] = guided_[r];
    ++count;
  }
  return count;
}

// Refit and match again, a few rounds, from the final hypothesis's inliers (as the rounds'
// matches grow, a far line's azimuth pins the yaw that two near lines left loose); a round is kept
// when it matches at least as many query lines as the one before.
void Localizer::guidedMatches(const LocateQuery& query, LocateResult* result) {
  guided_count_ = 0;
  if (guided_.empty() || !best_.valid) return;
  LevelPose pose = best_.pose;
  std::size_t count = guidedPass(query, pose, true);
  Span<const LineCorrespondence> fit(inliers_.data(), inlier_count_);
  for (int round = 0; round < 3; ++round) {
    LevelPose refitted = pose;
    if (!refitAzimuths(query, fit, &refitted)) break;
    const std::size_t refitted_count = guidedPass(query, refitted, true);
    if (refitted_count < count) {
      (void)guidedPass(query, pose, true);
      break;
    }
    pose = refitted;
    count = refitted_count;
    fit = Span<const LineCorrespondence>(guided_.data(), count);
  }
  guided_count_ = count;
  result->guided_matches = Span<const LineCorrespondence>(guided_.data(), guided_count_);
  result->guided_pose = pose;
}

}  // namespace mapfix
