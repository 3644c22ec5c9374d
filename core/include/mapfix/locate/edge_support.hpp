#pragma once
// How much of a pose's visible model outline the image shows: every model edge (all directions:
// the roof's and walls' horizontals and slanted edges too, not only the verticals the hashing
// uses) that the hidden-line test (model/visible_lines.hpp) keeps at the pose, walked along the
// image's Canny edge map (image/edge_line_check.hpp: a sample hits on the line or one pixel
// across it). The share is length-weighted: walk samples that hit over all walk samples.
//
// Used by LocalizerConfig::edge_check_ratio to tell a near-symmetric building (Castle-simu's
// tower) from itself turned by 90 or 180 degrees: the turned pose puts the other edges of the
// model where the image has none (docs/LOCALIZATION.md section 7 "Castle-simu", session 11).
// init() carves every buffer from the arena; score() never allocates.
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/locate/locate_types.hpp"
#include "mapfix/model/scene.hpp"
#include "mapfix/model/visible_lines.hpp"

namespace mapfix {

struct EdgeSupportConfig {
  VisibleLinesConfig visible;
  std::size_t max_segments = 2048;  // visible pieces scored per pose (the rest is left out)
  double min_length_px = 10.0;      // shorter pieces are too short to walk
  int end_margin_px = 3;            // samples skipped at each end (Canny rounds corners off)
  int graded_radius_px = 4;         // a graded score's reach across each piece (gradeEdgeLine)
};

struct EdgeSupportScore {
  std::uint32_t segments = 0;  // visible pieces walked
  std::uint32_t samples = 0;   // walk samples over all of them
  std::uint32_t hits = 0;
  std::uint32_t closeness = 0;  // a graded score's gradeEdgeLine sum (0 when not graded)
  double share() const { return samples > 0 ? double(hits) / double(samples) : 0.0; }
};

// How much of a hypothesis's own matched model lines (its inliers' database lines, their 3D end
// points) a pose can see: the hidden-line test's visible pieces at the pose that lie along each
// matched line (collinear in 3D), length-weighted. A database line is a piece of a model edge seen
// from its view; a pose 50 m from that view (the block's far wrong singles) may see it from
// behind a building, behind the camera or outside the image (docs/LOCALIZATION.md section 7
// "Outdoor block", session 12 visibility recheck).
struct MatchedVisibility {
  std::uint32_t lines = 0;       // matched lines measured
  std::uint32_t seen_lines = 0;  // of them, with a visible piece along them
  double length_m = 0.0;         // their 3D length
  double visible_m = 0.0;        // of it, visible at the pose
  double share() const { return length_m > 0 ? visible_m / length_m : 0.0; }
};

class EdgeSupport {
 public:
  static std::size_t arenaBytes(const Intrinsics& intrinsics, const EdgeSupportConfig& config);
  [[nodiscard]] Status init(const Camera& camera, const EdgeSupportConfig& config, Arena* arena);
  // `edges`: an EdgeDetector::edgeMap() of the frame (readable one pixel outside its bounds).
  // `graded`: the closeness too (climbOutline's; misses read up to 2 x graded_radius_px + 1 pixels).
  [[nodiscard]] Status score(const SceneView& scene, ImageView<const std::uint8_t> edges,
                             const Pose& camera_T_model, EdgeSupportScore* out, bool graded = false);
  // The visible pieces of the last score() projected at `camera_T_model`, without the hidden-line
  // test (four fifths of a score's cost): climbOutline's trials, a fraction of a degree from that
  // pose, see what it sees. Pieces are clipped to the image; a piece reaching behind the camera is
  // left out. kInvalidArgument before any score().
  [[nodiscard]] Status rescore(ImageView<const std::uint8_t> edges, const Pose& camera_T_model,
                               EdgeSupportScore* out, bool graded) const;
  // The visible share of `matches`' database lines (`lines`: LocateDb::lines) at the pose.
  [[nodiscard]] Status matchedVisibility(const SceneView& scene, const Pose& camera_T_model,
                                         Span<const DbLine> lines, Span<const LineCorrespondence> matches,
                                         MatchedVisibility* out);

 private:
  void walk(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
            bool graded, EdgeSupportScore* out) const;
  EdgeSupportConfig config_;
  Camera camera_;
  bool scored_ = false;  // segments_ holds a score()'s pieces
  VisibleLines visible_;
  ExternalVector<VisibleSegment> segments_;
  bool initialized_ = false;
};

// What the localizer asks of the image about a pose (LocateQuery::image_support): the caller owns
// the frame's edge map and the model, core only the question.
class PoseImageSupport {
 public:
  virtual ~PoseImageSupport() = default;
  // How much of the pose's visible model outline the frame shows; false: unknown.
  virtual bool support(const Pose& camera_T_model, EdgeSupportScore* score) = 0;
  // The same with EdgeSupportScore::closeness (climbOutline's); left as support(), the climb goes
  // by hits alone.
  virtual bool gradedSupport(const Pose& camera_T_model, EdgeSupportScore* score) {
    return support(camera_T_model, score);
  }
  // climbOutline's trials near `camera_T_model` come between these two: gradedSupport may score
  // them on what is visible there (EdgeSupport::rescore). Left as they are, every trial is rendered.
  virtual void beginClimb(const Pose& /*camera_T_model*/) {}
  virtual void endClimb() {}
  // How much of the matched database lines the pose sees through the caller's model (no image
  // needed, the model is the caller's too); false: unknown (no model).
  virtual bool matchedVisibility(const Pose& /*camera_T_model*/, Span<const DbLine> /*lines*/,
                                 Span<const LineCorrespondence> /*matches*/, MatchedVisibility* /*out*/) {
    return false;
  }
};

// climbOutline's pattern search: each camera axis, both ways, turned about the camera centre by
// step_rad and moved by step_rad x depth_m (the scene's depth: a move that shifts it across the
// image as far as the turn); and orbited about the camera's x and y axes through the point depth_m
// ahead by orbit_ratio x step_rad (the scene at that depth stays put while the rest swings: a
// hypothesis's yaw error traded for a shift that keeps its few matched lines in place, which no
// single turn or move undoes; coarsest level only), at `levels` step sizes, each half the one
// before.
struct OutlineClimb {
  double step_rad = 0.0;
  int levels = 2;  // LocalizerConfig::outline_climb_levels'
  double depth_m = 1.0;
  // An orbit barely moves the scene near its pivot, so it steps further than a turn (0: no orbits;
  // 2 and 4 gave the same totals on Castle-simu's draws 1-300).
  double orbit_ratio = 4.0;
};

// The most image-edge hits near `start` (its score `start_score`): a pose resected from a rival's
// few corners, or a hypothesis under the AHRS tilt, can sit degrees and centimetres off the edges
// of its own building, where the 1-pixel hit band misses much of the outline
// (LocalizerConfig::outline_climb_step_rad). The search climbs the graded score (closeness, then
// hits; PoseImageSupport::gradedSupport, between beginClimb and endClimb), then polishes the hits
// at the finest step from the most met, and returns the support() of the pose with the most hits
// met (rendered afresh), or `start_score` when that has no more hits than it: never fewer;
// `*refined` gets the pose returned's (may be null). Allocates nothing.
EdgeSupportScore climbOutline(PoseImageSupport& image, const Pose& start, const EdgeSupportScore& start_score,
                              const OutlineClimb& climb, Pose* refined);

}  // namespace mapfix
