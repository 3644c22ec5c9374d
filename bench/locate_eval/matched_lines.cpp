#include "matched_lines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mapfix/locate/edge_support.hpp"

namespace mapfix::locate_eval {

namespace {

const char* whereEnd(const Camera& camera, const Eigen::Vector3d& p_camera, Eigen::Vector2d* uv) {
  if (p_camera.z() <= 0) return "behind";
  if (!camera.project(p_camera, uv, 1e-6)) return "unprojectable";
  const Intrinsics& k = camera.intrinsics();
  const bool inside = uv->x() >= 0 && uv->y() >= 0 && uv->x() <= k.width - 1 && uv->y() <= k.height - 1;
  return inside ? "in image" : "off image";
}

// A scorer of its own (the locator's is busy), with the hidden-line test's front-face rule or without.
struct Scorer {
  std::vector<unsigned char> memory;
  EdgeSupport support;
  bool init(const Camera& camera, bool front_face) {
    EdgeSupportConfig config;
    config.visible.require_front_face = front_face;
    memory.assign(EdgeSupport::arenaBytes(camera.intrinsics(), config), 0);
    Arena arena(memory.data(), memory.size());
    return ok(support.init(camera, config, &arena));
  }
  bool seen(const SceneView& scene, const LocateDb& db, const Pose& pose, const LineCorrespondence& match,
            MatchedVisibility* one) {
    return ok(support.matchedVisibility(scene, pose, db.lines, Span<const LineCorrespondence>(&match, 1),
                                        one)) &&
           one->seen_lines > 0;
  }
};

}  // namespace

void debugUnseenMatchedLines(const SceneView& scene, const Camera& camera, const LocateDb& db,
                             const LocateResult& result) {
  Scorer with_rule, without_rule;
  if (!with_rule.init(camera, true) || !without_rule.init(camera, false)) return;
  for (const LineCorrespondence& match : result.inlier_matches) {
    MatchedVisibility one, loose;
    if (with_rule.seen(scene, db, result.camera_T_model, match, &one)) continue;
    const bool back_faces_only = without_rule.seen(scene, db, result.camera_T_model, match, &loose);
    const DbLine& line = db.lines[match.line];
    std::printf("  unseen matched line %u (view %u, edge %u, %.2f m):", match.line, db.viewOfLine(match.line),
                line.edge, one.length_m);
    for (const double* end : {line.top_model, line.bottom_model}) {
      const Eigen::Vector3d p = result.camera_T_model.apply(Eigen::Vector3d(end[0], end[1], end[2]));
      Eigen::Vector2d uv(0, 0);
      const char* where = whereEnd(camera, p, &uv);
      std::printf(" end z %.2f m (%.0f, %.0f) %s;", p.z(), uv.x(), uv.y(), where);
    }
    std::printf(" %s\n", back_faces_only ? "hidden by the front-face rule only" : "hidden or outside");
  }
}

}  // namespace mapfix::locate_eval

namespace mapfix::locate_eval {

namespace {

// Pixel distance of `px` from the image line through the projections of a and b (camera frame).
double lineDistancePx(const Camera& camera, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector2d& px) {
  Eigen::Vector2d ua, ub;
  if (!camera.project(a, &ua, 1e-6) || !camera.project(b, &ub, 1e-6)) return -1;
  const Eigen::Vector2d d = (ub - ua).normalized();
  const Eigen::Vector2d r = px - ua;
  return std::abs(d.x() * r.y() - d.y() * r.x());
}

}  // namespace

double tiltFromAhrsDeg(const LocateQuery& query, const Eigen::Matrix3d& level_R_model, const Pose& pose) {
  const Eigen::Vector3d up_ahrs = query.frames[0].camera_R_level * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_pose = pose.rotation * level_R_model.transpose() * Eigen::Vector3d::UnitZ();
  return std::acos(std::min(1.0, up_ahrs.dot(up_pose))) * 180.0 / 3.14159265358979;
}

void debugControlPoints(const Camera& camera, const LocateDb& db, const LocateQuery& query,
                        const Eigen::Matrix3d& level_R_model, const LocateResult& result, const Pose& truth) {
  std::printf("  tilt from the AHRS: located %.2f deg, truth %.2f deg\n",
              tiltFromAhrsDeg(query, level_R_model, result.camera_T_model),
              tiltFromAhrsDeg(query, level_R_model, truth));
  for (const LineCorrespondence& match : result.inlier_matches) {
    const QueryLine& ql = query.lines[match.query];
    const DbLine& line = db.lines[match.line];
    const Eigen::Vector3d ends[2] = {Eigen::Vector3d(line.top_model[0], line.top_model[1], line.top_model[2]),
                                     Eigen::Vector3d(line.bottom_model[0], line.bottom_model[1],
                                                     line.bottom_model[2])};
    const Eigen::Vector2d px[2] = {ql.top_px, ql.bottom_px};
    std::printf("  matched q%u -> line %u (edge %u) corners %u:", match.query, match.line, line.edge,
                unsigned(ql.corner_ends));
    for (const Pose* pose : {&result.camera_T_model, &truth}) {
      const Eigen::Vector3d a = pose->apply(ends[0]), b = pose->apply(ends[1]);
      std::printf(" %s line %.1f %.1f px ends", pose == &truth ? "truth" : "located",
                  lineDistancePx(camera, a, b, px[0]), lineDistancePx(camera, a, b, px[1]));
      for (int e = 0; e < 2; ++e) {
        Eigen::Vector2d uv(0, 0);
        const bool in = camera.project(e == 0 ? a : b, &uv, 1e-6);
        std::printf(" %.1f", in ? (uv - px[e]).norm() : -1.0);
      }
      std::printf(";");
    }
    std::printf("\n");
  }
}

}  // namespace mapfix::locate_eval
