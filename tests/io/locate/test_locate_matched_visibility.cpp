// LocalizerConfig::min_matched_visible_share (docs/LOCALIZATION.md section 7 "Outdoor block",
// session 12 visibility recheck): a located single frame's matched database lines asked again at
// its resected pose through the model. The block's unseen view is located and sees its matched
// lines there; a pose that cannot see them (the same answer asked for the camera turned half round,
// as the block eval's far wrong frames were placed where their lines are hidden) is refused with the
// floor and located without it; no model (no image support): nothing changes; no allocation.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "block_query.hpp"
#include "located_run.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/locate/edge_support.hpp"

using namespace mapfix;

namespace {

// The model's answer as FrameLocator gives it, optionally for the camera turned half round about
// its vertical axis at the same place (every matched line behind it).
class ModelVisibility final : public PoseImageSupport {
 public:
  ModelVisibility(const SceneView& scene, bool turn_away) : scene_(scene), turn_away_(turn_away) {
    const EdgeSupportConfig config = io::LocateFramesOptions::openModelVisibility();
    memory_.resize(EdgeSupport::arenaBytes(test::blockCamera(), config));
    Arena arena(memory_.data(), memory_.size());
    REQUIRE(ok(scorer_.init(Camera(test::blockCamera()), config, &arena)));
  }
  bool support(const Pose&, EdgeSupportScore*) override { return false; }  // no image
  bool matchedVisibility(const Pose& camera_T_model, Span<const DbLine> lines,
                         Span<const LineCorrespondence> matches, MatchedVisibility* out) override {
    const Eigen::Matrix3d half_turn =
        Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Pose asked = turn_away_
                           ? Pose(half_turn * camera_T_model.rotation, half_turn * camera_T_model.translation)
                           : camera_T_model;
    return ok(scorer_.matchedVisibility(scene_, asked, lines, matches, out));
  }

 private:
  SceneView scene_;
  bool turn_away_;
  std::vector<unsigned char> memory_;
  EdgeSupport scorer_;
};

}  // namespace

TEST_CASE("min_matched_visible_share: a pose that cannot see its own matched lines is refused") {
  const io::SceneData scene = test::blockScene();
  const test::MapDb map(test::blockMesh());
  const Pose truth = test::nearBestView(map.db.db);
  test::ModelQuery model(scene, truth);
  ModelVisibility seen(scene.view(), false), away(scene.view(), true);
  LocateQuery query = model.query;
  LocalizerConfig config;
  config.min_matched_visible_share = 0.5;

  query.image_support = &seen;
  const test::LocatedRun right = test::locateOnce(map.db.db, query, config);
  query.image_support = &away;
  const test::LocatedRun refused = test::locateOnce(map.db.db, query, config);
  query.image_support = nullptr;
  const test::LocatedRun unknown = test::locateOnce(map.db.db, query, config);
  LocalizerConfig off;
  off.report_matched_visibility = true;
  query.image_support = &away;
  const test::LocatedRun reported = test::locateOnce(map.db.db, query, off);
  const MatchedVisibility& v = right.result.matched_visibility;
  MESSAGE("located: " << test::summary(right) << ", matched visible " << v.share() << " (" << v.seen_lines
                      << " of " << v.lines << " lines); turned away: " << test::summary(refused));

  REQUIRE(ok(right.result.status));
  CHECK(positionError(right.result.camera_T_model, truth) < 0.05);
  CHECK(v.lines == right.result.inlier_matches.size());
  CHECK(v.share() > 0.9);
  CHECK_FALSE(ok(refused.result.status));
  CHECK(std::string(refused.result.reason) == "the pose hides its own matched lines");
  CHECK(refused.result.matched_visibility.lines > 0);
  CHECK(refused.result.matched_visibility.share() == 0.0);
  REQUIRE(ok(unknown.result.status));  // no model: not asked
  CHECK(unknown.result.matched_visibility.lines == 0);
  CHECK(unknown.result.camera_T_model.translation == right.result.camera_T_model.translation);
  REQUIRE(ok(reported.result.status));  // report only: the same pose, the share beside it
  CHECK(reported.result.camera_T_model.translation == right.result.camera_T_model.translation);
  CHECK(reported.result.matched_visibility.share() == 0.0);
  CHECK(right.allocations == 0);
  CHECK(refused.allocations == 0);
  CHECK(reported.allocations == 0);
}
