#pragma once
// The stage breakdown: every stage of Tracker::track() timed by calling the core component the
// tracker calls, on the inputs the tracker sees at that frame (the frame, and the tracker's own
// filter state just before track(): its prediction, its visible lines, its segments). The tracker
// has no timing hook (and core has no clock); these are separate instances with the tracker's
// configuration, so their times are those of one pass of each stage. track() runs the matching
// and the P2L three to six times (shrinking distances, a retry from the prediction); the
// end-to-end time is measured on track() itself.
#include <array>
#include <cstdint>
#include <vector>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix::bench {

enum class Stage : int {
  kPredict,
  kVisibleLines,
  kGradients,
  kCanny,
  kSegments,
  kCorners,
  kFeatures,
  kMatch,
  kP2l,
  kP2p,
  kUpdate,
  kCount
};
constexpr int kStageCount = int(Stage::kCount);
const char* stageKey(Stage s);   // short JSON key
const char* stageName(Stage s);  // table text

using StageTimes = std::array<double, kStageCount>;  // ms of thread CPU time; < 0: did not run

class StageProbe {
 public:
  // Sizes and inits every component as the tracker does for `config`; false when one fails.
  bool init(const TrackerConfig& config, const Camera& camera, const SceneView& scene);
  // Times each stage once on `image` from the state `ekf` (a copy of the tracker's filter just
  // before it tracks this frame).
  void measure(ConstImageU8 image, std::int64_t t_us, const PoseEkf& ekf, StageTimes* out);

 private:
  void timeFeatures(ConstImageU8 image, StageTimes* out);
  bool buildObservations();

  TrackerConfig config_;
  Camera camera_;
  SceneView scene_;
  std::vector<std::uint8_t> memory_;
  Arena arena_;
  EdgeDetector canny_, gradients_only_;
  SegmentExtractor segmenter_;
  CornerDetector corners_;
  LineFeatureExtractor features_;
  VisibleLines visible_lines_;
  P2lResection p2l_;
  P2pResection p2p_;
  ExternalVector<LineSegment> segments_;
  ExternalVector<Corner> corner_list_;
  ExternalVector<VisibleSegment> visible_;
  ExternalVector<Segment2> model_2d_, image_2d_;
  ExternalVector<LineMatch> matches_;
  ExternalVector<Line3> lines_;
  ExternalVector<LinePointObservation> points_;
  ExternalVector<LinePointEstimate> estimates_;
  ExternalVector<PointObservation> p2p_points_;
  std::vector<std::int32_t> line_of_model_;
};

}  // namespace mapfix::bench
