#include "stages.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/bench/stats.hpp"

namespace mapfix::bench {
namespace {

struct StageText {
  const char* key;
  const char* name;
};
constexpr StageText kStages[kStageCount] = {
    {"predict", "fusion: EKF predict"},
    {"visible_lines", "visible-line rendering (depth buffer, hidden lines)"},
    {"gradients", "blur + Sobel gradients + NMS (Canny with both thresholds at the largest possible gradient)"},
    {"canny", "edges: Canny (blur, gradients, NMS, hysteresis)"},
    {"segments", "segments (chains, splits, merges, fits)"},
    {"corners", "corners (junctions, classification)"},
    {"features", "line features: complete extraction (edges to V/H features)"},
    {"match", "matching, one pass (10 px)"},
    {"p2l", "P2L resection, one robust solve from the prediction"},
    {"p2p", "P2P resection on the P2L's model points"},
    {"update", "fusion: gate test + EKF pose update"},
};

template <typename F>
double timed(F&& f) {
  const double t0 = threadMs();
  f();
  return threadMs() - t0;
}

}  // namespace

const char* stageKey(Stage s) { return kStages[int(s)].key; }
const char* stageName(Stage s) { return kStages[int(s)].name; }

bool StageProbe::init(const TrackerConfig& config, const Camera& camera, const SceneView& scene) {
  config_ = config;
  camera_ = camera;
  scene_ = scene;
  const Intrinsics& k = camera.intrinsics();
  const LineFeatureConfig& f = config.features;
  const std::size_t max_points = 2 * config.max_matches;
  memory_.resize(Tracker::arenaBytes(config, k) + 2 * EdgeDetector::requiredBytes(k.width, k.height) +
                 SegmentExtractor::requiredBytes(f.segments, k.width, k.height) +
                 CornerDetector::requiredBytes(f.corners, f.segments.max_segments, k.width, k.height) +
                 std::size_t(f.segments.max_segments) * sizeof(LineSegment) +
                 std::size_t(f.corners.max_corners) * sizeof(Corner) + (1u << 16));
  arena_ = Arena(memory_.data(), memory_.size());
  CannyConfig never = f.canny;
  never.low_threshold = never.high_threshold = 2040;  // the largest L1 Sobel magnitude of 8-bit data
  bool good = ok(canny_.init(f.canny, k.width, k.height, arena_)) &&
              ok(gradients_only_.init(never, k.width, k.height, arena_)) &&
              ok(segmenter_.init(f.segments, k.width, k.height, arena_)) &&
              ok(corners_.init(f.corners, f.segments.max_segments, k.width, k.height, arena_)) &&
              ok(features_.init(f, k.width, k.height, arena_)) && ok(visible_lines_.init(camera, config.visible, &arena_)) &&
              ok(p2l_.init(arena_, max_points, config.max_visible, config.resection)) &&
              ok(p2p_.init(max_points, config.resection));
  segments_.bind(arena_.allocate<LineSegment>(std::size_t(f.segments.max_segments)));
  corner_list_.bind(arena_.allocate<Corner>(std::size_t(f.corners.max_corners)));
  visible_.bind(arena_.allocate<VisibleSegment>(config.max_visible));
  model_2d_.bind(arena_.allocate<Segment2>(config.max_visible));
  image_2d_.bind(arena_.allocate<Segment2>(std::size_t(f.segments.max_segments)));
  matches_.bind(arena_.allocate<LineMatch>(config.max_matches));
  lines_.bind(arena_.allocate<Line3>(config.max_visible));
  points_.bind(arena_.allocate<LinePointObservation>(max_points));
  estimates_.bind(arena_.allocate<LinePointEstimate>(max_points));
  p2p_points_.bind(arena_.allocate<PointObservation>(max_points));
  line_of_model_.assign(config.max_visible, -1);
  return good && !arena_.failed();
}

void StageProbe::timeFeatures(ConstImageU8 image, StageTimes* out) {
  StageTimes& t = *out;
  t[int(Stage::kGradients)] = timed([&] { (void)gradients_only_.detect(image); });
  t[int(Stage::kCanny)] = timed([&] { (void)canny_.detect(image); });
  t[int(Stage::kSegments)] = timed([&] { (void)segmenter_.extract(canny_, segments_); });
  t[int(Stage::kCorners)] = timed([&] { (void)corners_.detect(segments_, VerticalReference(), corner_list_); });
  t[int(Stage::kFeatures)] = timed([&] { (void)features_.extract(image); });
}

// As the tracker builds them: the model line of each matched visible segment, both end points of
// each matched image segment with a least-squares end point's sigma.
bool StageProbe::buildObservations() {
  lines_.clear();
  points_.clear();
  std::fill(line_of_model_.begin(), line_of_model_.end(), -1);
  const Span<const LineSegment> segments = features_.segments();
  for (const LineMatch& m : matches_) {
    std::int32_t& line = line_of_model_[m.model];
    if (line < 0) {
      Result<Line3> l3 = Line3::fromTwoPoints(visible_[m.model].p_model[0], visible_[m.model].p_model[1]);
      if (!l3.ok()) continue;
      line = std::int32_t(lines_.size());
      if (!lines_.push_back(*l3)) return false;
    }
    const LineSegment& seg = segments[m.image];
    const double sigma =
        std::max(config_.min_point_sigma_px, 2.0 * seg.sigma_px / std::sqrt(double(std::max(seg.support, 1))));
    for (const Eigen::Vector2d& uv : {seg.p0, seg.p1}) {
      if (!points_.push_back(LinePointObservation{uv, std::uint32_t(line), sigma})) return false;
    }
  }
  return int(lines_.size()) >= config_.min_lines;
}

void StageProbe::measure(ConstImageU8 image, std::int64_t t_us, const PoseEkf& ekf_before, StageTimes* out) {
  StageTimes& t = *out;
  t.fill(-1.0);
  PoseEkf ekf = ekf_before;
  t[int(Stage::kPredict)] = timed([&] { (void)ekf.predict(t_us); });
  const Pose predicted = ekf.cameraTModel();
  t[int(Stage::kVisibleLines)] = timed([&] { (void)visible_lines_.compute(scene_, predicted, &visible_); });
  timeFeatures(image, out);
  model_2d_.clear();
  for (const VisibleSegment& v : visible_) (void)model_2d_.push_back(Segment2{v.uv[0], v.uv[1]});
  image_2d_.clear();
  for (const LineSegment& s : features_.segments()) (void)image_2d_.push_back(Segment2{s.p0, s.p1});
  LineMatchConfig match = config_.match;
  match.max_distance_px = config_.pass_distance_px[0];
  t[int(Stage::kMatch)] = timed([&] { (void)matchLines(model_2d_.span(), image_2d_.span(), match, matches_); });
  if (!buildObservations() || !estimates_.resize(points_.size())) return;
  ResectionResult p2l;
  t[int(Stage::kP2l)] = timed([&] { p2l = p2l_.solve(camera_, lines_.span(), points_.span(), predicted, estimates_.span()); });
  if (!p2l.ok()) return;
  p2p_points_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i)
    (void)p2p_points_.push_back(PointObservation{estimates_[i].p_model, points_[i].uv_px, points_[i].sigma_px});
  t[int(Stage::kP2p)] = timed([&] { (void)p2p_.solve(camera_, p2p_points_.span(), p2l.camera_T_model); });
  t[int(Stage::kUpdate)] = timed([&] {
    const Matrix6d cov = resectionToEkfCovariance(p2l.camera_T_model, p2l.covariance);
    if (ekf.insideGate(p2l.camera_T_model, cov)) (void)ekf.updatePose(p2l.camera_T_model, cov);
  });
}

}  // namespace mapfix::bench
