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
};

struct EdgeSupportScore {
  std::uint32_t segments = 0;  // visible pieces walked
  std::uint32_t samples = 0;   // walk samples over all of them
  std::uint32_t hits = 0;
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
  [[nodiscard]] Status score(const SceneView& scene, ImageView<const std::uint8_t> edges,
                             const Pose& camera_T_model, EdgeSupportScore* out);
  // The visible share of `matches`' database lines (`lines`: LocateDb::lines) at the pose.
  [[nodiscard]] Status matchedVisibility(const SceneView& scene, const Pose& camera_T_model,
                                         Span<const DbLine> lines, Span<const LineCorrespondence> matches,
                                         MatchedVisibility* out);

 private:
  EdgeSupportConfig config_;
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
  // How much of the matched database lines the pose sees through the caller's model (no image
  // needed, the model is the caller's too); false: unknown (no model).
  virtual bool matchedVisibility(const Pose& /*camera_T_model*/, Span<const DbLine> /*lines*/,
                                 Span<const LineCorrespondence> /*matches*/, MatchedVisibility* /*out*/) {
    return false;
  }
};

// climbOutline's pattern search: each camera axis, both ways, turned about the camera centre by
// step_rad and moved by step_rad x depth_m (the scene's depth: a move that shifts it across the
// image as far as the turn), at `levels` step sizes, each half the one before.
struct OutlineClimb {
  double step_rad = 0.0;
  int levels = 2;  // LocalizerConfig::outline_climb_levels'
  double depth_m = 1.0;
};

// The most image-edge hits near `start` (its score `start_score`): a pose resected from a rival's
// few corners, or a hypothesis under the AHRS tilt, can sit a degree or two and a few centimetres
// off the edges of its own building, where the 1-pixel hit band misses much of the outline
// (LocalizerConfig::outline_climb_step_rad). Never fewer hits than `start_score`; `*refined` gets
// the pose climbed to (may be null). Allocates nothing.
EdgeSupportScore climbOutline(PoseImageSupport& image, const Pose& start, const EdgeSupportScore& start_score,
                              const OutlineClimb& climb, Pose* refined);

}  // namespace mapfix
