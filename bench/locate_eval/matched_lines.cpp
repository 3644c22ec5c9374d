#include "matched_lines.hpp"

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
