#include "mapfix/io/locate_frames.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/locate/query_builder.hpp"

namespace mapfix::io {

namespace {

std::int64_t steadyMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// kBoth: the segment lines after feature_end that lie on a corner feature of the same frame
// (mid azimuths within 0.01 rad) are dropped; the feature, with its corner ends and class, stays.
void dropCoveredLines(std::size_t frame_start, std::size_t feature_end, IVector<QueryLine>* lines) {
  for (std::size_t i = lines->size(); i-- > feature_end;) {
    const QueryLine& l = (*lines)[i];
    bool covered = false;
    for (std::size_t j = frame_start; j < feature_end && !covered; ++j) {
      const QueryLine& f = (*lines)[j];
      const double dx = 0.5 * (l.top_view.x() + l.bottom_view.x() - f.top_view.x() - f.bottom_view.x());
      covered = std::abs(std::remainder(dx, kTwoPi)) < 0.01;
    }
    if (covered) lines->eraseUnordered(i);
  }
}

bool usesPlumbLines(const LocateFramesOptions& options) {
  return options.plumb_lines && options.lines != QueryLineSource::kCornerFeatures;
}

// The frame's answer to the localizer's edge check (the line features' Canny edges of the last frame)
// and visibility recheck (the model's hidden lines at a pose).
class FrameEdgeSupport final : public PoseImageSupport {
 public:
  void bind(const SceneView* scene, EdgeSupport* scorer, EdgeSupport* visibility,
            const LineFeatureExtractor* features) {
    scene_ = scene;
    scorer_ = scorer;
    visibility_ = visibility;
    features_ = features;
  }
  bool support(const Pose& camera_T_model, EdgeSupportScore* score) override {
    return ok(scorer_->score(*scene_, features_->edges().edgeMap(), camera_T_model, score));
  }
  bool gradedSupport(const Pose& camera_T_model, EdgeSupportScore* score) override {
    const ImageView<const std::uint8_t> edges = features_->edges().edgeMap();
    return ok(climbing_ ? scorer_->rescore(edges, camera_T_model, score, true)
                        : scorer_->score(*scene_, edges, camera_T_model, score, true));
  }
  // The climb's trials on the visible pieces at its start (one render instead of one per trial).
  void beginClimb(const Pose& camera_T_model) override {
    EdgeSupportScore start;
    climbing_ = ok(scorer_->score(*scene_, features_->edges().edgeMap(), camera_T_model, &start));
  }
  void endClimb() override { climbing_ = false; }
  // The model's hidden-line test at the pose (LocateFramesOptions::matched_visibility's).
  bool matchedVisibility(const Pose& camera_T_model, Span<const DbLine> lines,
                         Span<const LineCorrespondence> matches, MatchedVisibility* out) override {
    return visibility_ != nullptr &&
           ok(visibility_->matchedVisibility(*scene_, camera_T_model, lines, matches, out));
  }

 private:
  const SceneView* scene_ = nullptr;
  EdgeSupport* scorer_ = nullptr;
  EdgeSupport* visibility_ = nullptr;
  const LineFeatureExtractor* features_ = nullptr;
  bool climbing_ = false;
};

}  // namespace

struct FrameLocator::State {
  LocateFramesOptions options;
  LocateDb db;
  Camera camera;
  std::vector<unsigned char> memory;
  Arena arena;
  std::size_t localizer_mark = 0;  // where the localizer's share of the arena starts
  LocalizerConfig localizer_config;
  LineFeatureExtractor features;
  VerticalLineExtractor vertical_lines;
  PlumbLineScanner plumb;
  std::vector<LineSegment> frame_segment_storage;  // a frame's image segments and its plumb segments
  ExternalVector<LineSegment> frame_segments;
  Localizer localizer;
  std::vector<QueryLine> line_storage;
  ExternalVector<QueryLine> lines;
  std::vector<QueryLine> frame_line_storage;  // a sweep's lines before the merge (more control points)
  std::vector<QuerySegment> segment_storage;  // a sweep's image segments (sweep_vanishing_points)
  std::size_t segment_count = 0;
  std::vector<QueryFrame> frames;
  LocateQuery query;
  // useScene: the model and the edge check's own memory (apart from the arena sized in init).
  SceneView scene;
  std::vector<unsigned char> edge_memory, visibility_memory;
  EdgeSupport edge_scorer, visibility_scorer;
  FrameEdgeSupport edge_support;
  bool has_scene = false;
};

// A sweep's frame segments for the resection's vanishing points, while the storage sized at init
// lasts (empty unless sweep_vanishing_points).
void addFrameSegments(Span<const LineSegment> segments, std::uint16_t frame, double min_length_px,
                      std::vector<QuerySegment>* storage, std::size_t* count) {
  for (const LineSegment& segment : segments) {
    if (*count >= storage->size()) return;
    if (segment.length() < min_length_px) continue;
    (*storage)[(*count)++] = QuerySegment{segment.p0, segment.p1, frame};
  }
}

FrameLocator::FrameLocator() : state_(new State) {}
FrameLocator::~FrameLocator() = default;

const LocateQuery& FrameLocator::query() const { return state_->query; }
const Localizer& FrameLocator::localizer() const { return state_->localizer; }

LocalizerConfig FrameLocator::localizerConfig(const LocateFramesOptions& options) {
  LocalizerConfig config = options.localizer;
  if (config.clock_us == nullptr) config.clock_us = steadyMicros;  // for time_budget_ms
  config.max_frames = std::max(config.max_frames, options.max_frames);  // a sweep's frames each get a pose
  return config;
}

bool FrameLocator::init(const LocateDb& db, const Intrinsics& k, const LocateFramesOptions& options,
                        std::string* error, std::size_t localizer_bytes) {
  State& s = *state_;
  s.options = options;
  s.db = db;
  s.camera = Camera(k);
  if (!k.isValid()) {
    *error = "locate: intrinsics need an image size";
    return false;
  }
  const LocalizerConfig config = localizerConfig(options);
  const std::size_t bytes = LineFeatureExtractor::requiredBytes(options.features, k.width, k.height) +
                            std::max(Localizer::arenaBytes(config, db), localizer_bytes) +
                            VerticalLineExtractor::arenaBytes(options.vertical_lines) +
                            PlumbLineScanner::arenaBytes(options.plumb) + 4096;
  s.memory.assign(bytes, 0);
  s.arena = Arena(s.memory.data(), s.memory.size());
  if (!ok(s.features.init(options.features, k.width, k.height, s.arena))) {
    *error = "locate: line features cannot be set up for this image size";
    return false;
  }
  if (options.lines != QueryLineSource::kCornerFeatures &&
      !ok(s.vertical_lines.init(options.vertical_lines, &s.arena))) {
    *error = "locate: vertical-line settings are invalid";
    return false;
  }
  if (usesPlumbLines(options)) {
    if (!ok(s.plumb.init(options.plumb, k, &s.arena))) {
      *error = "locate: plumb-line settings are invalid";
      return false;
    }
    s.frame_segment_storage.resize(std::size_t(options.features.segments.max_segments) +
                                   options.plumb.max_segments);
    s.frame_segments.bind(Span<LineSegment>(s.frame_segment_storage.data(), s.frame_segment_storage.size()));
  }
  s.localizer_config = config;
  s.localizer_mark = s.arena.mark();
  const Status st = s.localizer.init(s.localizer_config, db, &s.arena);
  if (!ok(st)) {
    *error = std::string("locate: localizer: ") + statusString(st);
    return false;
  }
  s.line_storage.resize(options.localizer.max_query_lines);
  s.frame_line_storage.resize(options.localizer.max_query_lines);
  if (config.sweep_vanishing_points) s.segment_storage.resize(config.max_query_segments);
  s.lines.bind(Span<QueryLine>(s.line_storage.data(), s.line_storage.size()));
  s.frames.reserve(options.max_frames);
  return true;
}

bool FrameLocator::rebind(const LocateDb& db, std::string* error) {
  State& s = *state_;
  const std::size_t need = Localizer::arenaBytes(s.localizer_config, db);
  if (need > s.arena.capacity() - s.localizer_mark) {
    *error = "locate: the database needs " + std::to_string(need) + " bytes of localizer memory, " +
             std::to_string(s.arena.capacity() - s.localizer_mark) + " were sized at start-up";
    return false;
  }
  s.arena.release(s.localizer_mark);
  const Status st = s.localizer.init(s.localizer_config, db, &s.arena);
  if (!ok(st)) {  // cannot happen within the size checked above; the old database is bound again
    s.arena.release(s.localizer_mark);
    (void)s.localizer.init(s.localizer_config, s.db, &s.arena);
    *error = std::string("locate: localizer: ") + statusString(st);
    return false;
  }
  s.db = db;
  return true;
}

namespace {

bool initScorer(const Camera& camera, const EdgeSupportConfig& config, std::vector<unsigned char>* memory,
                EdgeSupport* scorer) {
  memory->assign(EdgeSupport::arenaBytes(camera.intrinsics(), config), 0);
  Arena arena(memory->data(), memory->size());
  return ok(scorer->init(camera, config, &arena));
}

}  // namespace

bool FrameLocator::useScene(const SceneView& scene, std::string* error) {
  State& s = *state_;
  s.has_scene = false;  // until the scorers are set up again in their new memory
  if (!initScorer(s.camera, s.options.edge_support, &s.edge_memory, &s.edge_scorer)) {
    *error = "locate: edge-check settings are invalid";
    return false;
  }
  // The recheck's scorer (a depth buffer and a vertex cache, ~3 MiB) only when the settings ask it.
  const LocalizerConfig& c = s.localizer_config;
  const bool recheck = c.min_matched_visible_share > 0 || c.report_matched_visibility;
  if (recheck &&
      !initScorer(s.camera, s.options.matched_visibility, &s.visibility_memory, &s.visibility_scorer)) {
    *error = "locate: matched-visibility settings are invalid";
    return false;
  }
  s.scene = scene;
  s.edge_support.bind(&s.scene, &s.edge_scorer, recheck ? &s.visibility_scorer : nullptr, &s.features);
  s.has_scene = true;
  return true;
}

// The segments the vertical-line extractor gets: the image's, and with plumb_lines the plumb scan's
// after them (a frame the scan cannot take, looking straight up or down, keeps the image's).
Span<const LineSegment> FrameLocator::frameSegments(ConstImageU8 image,
                                                    const Eigen::Matrix3d& camera_R_level) {
  State& s = *state_;
  if (!usesPlumbLines(s.options)) return s.features.segments();
  s.frame_segments.clear();
  for (const LineSegment& segment : s.features.segments()) (void)s.frame_segments.push_back(segment);
  (void)s.plumb.scan(image, s.camera, camera_R_level, &s.frame_segments);
  return Span<const LineSegment>(s.frame_segments.data(), s.frame_segments.size());
}

bool FrameLocator::locate(const std::vector<ConstImageU8>& images, const std::vector<RollPitchYaw>& ahrs,
                          LocateMethod method, LocateOutcome* out, std::string* error) {
  State& s = *state_;
  if (images.empty() || images.size() != ahrs.size() || images.size() > s.options.max_frames) {
    *error =
        "locate: want one AHRS sample per frame, 1 to " + std::to_string(s.options.max_frames) + " frames";
    return false;
  }
  // A fresh outcome, but the caller's frame_poses keep their capacity: a located frame must not allocate.
  std::vector<Pose> frame_poses = std::move(out->frame_poses);
  frame_poses.clear();
  *out = LocateOutcome();
  out->frame_poses = std::move(frame_poses);
  const bool sweep = images.size() > 1;
  const ViewKind kind = sweep ? ViewKind::kPanorama : ViewKind::kPerspective;
  s.lines.clear();
  s.frames.clear();
  s.segment_count = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t f = 0; f < images.size(); ++f) {
    QueryFrame frame;
    frame.camera_R_level = sweep ? cameraRLevel(ahrs[f]) : cameraRLevelHeadingFree(ahrs[f]);
    s.frames.push_back(frame);
    const Eigen::Vector3d gravity = gravityDirectionInCamera(frame.camera_R_level);
    if (!ok(s.features.extract(images[f], VerticalReference::fromGravity(gravity, s.camera.intrinsics())))) {
      // kCapacityExceeded still leaves valid (incomplete) features; anything else is a bad frame.
      if (s.features.features().empty()) {
        *error = "locate: frame " + std::to_string(f) + " cannot be processed";
        return false;
      }
    }
    const std::size_t frame_start = s.lines.size();
    if (s.options.lines != QueryLineSource::kGravitySegments) {
      (void)addFrameLines(s.features.features(), s.camera, frame.camera_R_level, std::uint16_t(f), kind,
                          s.options.min_line_px, &s.lines);
    }
    const std::size_t feature_end = s.lines.size();
    if (s.options.lines != QueryLineSource::kCornerFeatures) {
      (void)s.vertical_lines.addFrame(frameSegments(images[f], frame.camera_R_level), s.camera,
                                      frame.camera_R_level, std::uint16_t(f), kind, &s.lines,
                                      s.features.segments().size(), images[f]);
    }
    if (s.options.lines == QueryLineSource::kBoth) dropCoveredLines(frame_start, feature_end, &s.lines);
    if (sweep)
      addFrameSegments(s.features.segments(), std::uint16_t(f), s.localizer_config.vanishing_min_segment_px,
                       &s.segment_storage, &s.segment_count);
  }
  const std::size_t frame_lines = sweep ? s.lines.size() : 0;
  std::copy(s.lines.begin(), s.lines.begin() + std::ptrdiff_t(frame_lines), s.frame_line_storage.begin());
  if (sweep) mergeSweepLines(&s.lines, s.options.sweep_merge_rad);
  const auto t1 = std::chrono::steady_clock::now();
  s.query.kind = kind;
  s.query.lines = Span<const QueryLine>(s.lines.data(), s.lines.size());
  s.query.frames = Span<const QueryFrame>(s.frames.data(), s.frames.size());
  s.query.frame_lines = Span<const QueryLine>(s.frame_line_storage.data(), frame_lines);
  s.query.segments = Span<const QuerySegment>(s.segment_storage.data(), s.segment_count);
  s.query.camera = s.camera;
  // The AHRS yaw as a compass: the localizer uses it only with heading_window_rad > 0.
  s.query.heading_known = true;
  s.query.heading_rad = ahrs[0].yaw_rad;
  // The edge map is the last frame's: a single frame's own.
  s.query.image_support = s.has_scene && !sweep ? &s.edge_support : nullptr;
  const Status st = s.localizer.locate(s.query, method, &out->result);
  const auto t2 = std::chrono::steady_clock::now();
  if (!ok(st)) {
    *error = std::string("locate: ") + statusString(st);
    return false;
  }
  out->query_lines = s.lines.size();
  out->features_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out->locate_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  if (ok(out->result.status)) {
    for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
      out->frame_poses.push_back(out->result.framePose(s.query, f, s.localizer.levelRModel()));
    }
  }
  return true;
}

}  // namespace mapfix::io
