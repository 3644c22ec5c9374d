// Unique corners (LocalizerConfig::sweep_unique_corners, docs/LOCALIZATION.md section 7, "Session 9
// (corners)"): a sweep frame line's corner end is a control point only when no other model edge of
// the matched view has a corner within the end tolerance of it under the hypothesis. A pilaster's
// front and back edges (0.4 m apart) or its two sides (0.6 m) project a few pixels apart when seen
// along the facade, closer than the hypothesis's error: the end fits either, and the resection
// fitted to the wrong one is off by a fraction of that (measured: the block's merged sweeps).
#include <cmath>

#include "mapfix/locate/localizer.hpp"

namespace mapfix {

namespace {

Eigen::Vector3d vec3(const double (&v)[3]) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

bool Localizer::ambiguousCorners(const LocateQuery& query, const QueryLine& ql, std::uint32_t line) const {
  const DbLine& matched = db_.lines[line];
  const Pose camera_T_model = best_.pose.cameraTModel(level_R_model_, query.frames[ql.frame].camera_R_level);
  const double tolerance_px = config_.end_tolerance * query.camera.intrinsics().fx;
  const Eigen::Vector2d px[2] = {ql.top_px, ql.bottom_px};
  for (const DbLine& other : db_.viewLines(db_.viewOfLine(line))) {
    if (other.edge == matched.edge) continue;  // the same model edge (its other class in a fold)
    const Eigen::Vector3d ends[2] = {vec3(other.top_model), vec3(other.bottom_model)};
    for (int e = 0; e < 2; ++e) {
      if ((ql.corner_ends & (1u << e)) == 0) continue;
      Eigen::Vector2d uv;
      if (query.camera.project(camera_T_model.apply(ends[e]), &uv, 1e-6) &&
          (uv - px[e]).norm() < tolerance_px)
        return true;
    }
  }
  return false;
}

}  // namespace mapfix
