#pragma once
// The incremental model-based tracker (seed chapter 6, with the fixes chapter 5 asks for).
//
// Per frame: predict the pose with the EKF (constant velocity, or the autopilot's attitude);
// render the visible model lines at the prediction (occlusion-aware, near-plane clipped); extract
// straight segments and line features from the image; match image segments to projected model
// lines inside a search distance that follows the prediction's uncertainty; refine the pose with
// robust point-to-line resections over all matches, re-matching with shrinking distances; finish
// with a point-to-point resection on the model points the P2L estimated (seed steps 4-5); accept
// the pose only if it is well determined and inside the EKF's predicted error ellipsoid, then fuse
// it. A frame without an acceptable pose is `predicted`; past the EKF's uncertainty bound `lost`.
//
// Everything is sized at init() from the configuration and carved from one arena; track() never
// allocates.
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/fuse/ekf.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/image/line_features.hpp"
#include "mapfix/model/scene.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix/resection/p2l.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix/track/edge_polarity.hpp"
#include "mapfix/track/hypothesis_search.hpp"
#include "mapfix/track/line_matcher.hpp"
#include "mapfix/track/texture_points.hpp"

namespace mapfix {

enum class TrackStatus : std::uint8_t { kInit, kTracked, kPredicted, kLost };
const char* trackStatusName(TrackStatus status);

struct TrackerConfig {
  LineFeatureConfig features;
  VisibleLinesConfig visible;
  EkfConfig ekf = defaultEkfConfig();
  ResectionOptions resection = defaultResectionOptions();
  LineMatchConfig match;
  // The nearest-edge filter (keepNearestEdges, line_matcher.hpp) on every pass: of the image
  // segments matched to one model line, only those within this of the nearest one's line stay
  // (a parallel clutter edge beside a door frame goes, a broken edge's pieces stay); 0: off.
  double match_nearest_edge_px = 0.0;
  // Edge polarity (edge_polarity.hpp): model lines learn their contrast sign from accepted
  // poses, and matches of the opposite sign are refused.
  EdgePolarityConfig polarity;
  // Matching passes: the first distance grows with the prediction's pixel uncertainty (up to
  // max_search_px), the later ones are fixed; each pass re-projects the model at the newest pose.
  double pass_distance_px[3] = {10.0, 4.0, 2.0};
  double max_search_px = 40.0;
  double search_sigmas = 3.0;           // search distance = this many predicted pixel sigmas
  double min_point_sigma_px = 0.5;      // floor on the end points' sigma (model error, blur)
  // Model (map) error: the standard deviation per axis of a model vertex against the world, m.
  // It adds f * sigma / depth to every line's pixel sigma (both end points share it), a rigid
  // map offset to the pose measurement's translation, and it widens the start covariance; 0 for
  // an exact CAD model. Without it a survey map that is off by decimetres gives poses whose
  // covariance is 10-20 times too small: the gate then refuses the right poses and accepts wrong ones.
  double map_sigma_m = 0.0;
  // Share of the map error's variance in the filter's measurement noise. Consecutive poses share
  // the map's error (a bias of the track, not noise that fusing frames averages away): all of it
  // makes the filter lag behind the motion (corridor 0.41 m rmse), none lets it follow every jump
  // between the map's near-equal minima (campus 5.9 m); half: corridor 0.27 m, campus 0.93 m.
  double map_fuse_share = 0.5;
  // Matching distance of each model line on every pass: at least this many of its map-error
  // pixels (f sigma / depth): at the best pose a line of a block that is off by sigma lies about
  // that far from its edge, and a fixed 2 px pass keeps only the lines whose error happens to be
  // small (a biased subset). 0: the passes' fixed distances alone.
  double map_match_sigmas = 0.0;
  // The map error of a model line is shared by every image point on it, whatever number of
  // segments the line broke into (linePointSigmaPx); false: each segment's two points share it.
  bool map_share_per_line = true;
  int min_lines = 5;                    // distinct model lines a pose needs (4 barely fix 6 dof: mbt/cube)
  // With min_lines: the share of the model segments visible at the prediction a pose's lines must
  // reach (0: off), asking at most line_share_cap lines. A count fits one scene (Castle-simu's 12
  // of its ~20; a cube shows at most 9); a share alone fails where many small far pieces are in
  // view (the flights of scripts/run.sh match a quarter to a half). docs/TRACKER.md "Automatic start".
  double min_line_share = 0.0;
  int line_share_cap = 1000;
  double max_relative_position_std = 0.03;  // camera-centre std dev / distance to the scene
  double max_rotation_std_rad = 0.035;      // 2 degrees
  bool refine_with_p2p = true;
  bool retry_from_last_tracked = true;  // after predicted frames, also search from the last tracked pose
  std::size_t max_visible = 1024;       // visible model segments
  std::size_t max_matches = 1024;       // matched image segments
  // Model-guided edge search (ViSP's moving edges, beyond the seed): on the fine passes, a
  // visible model line no extracted segment matched is looked for along its normal in the
  // gradient magnitude, so low-contrast edges Canny's hysteresis dropped still count.
  bool guided_search = false;  // off by default: see docs/TRACKER.md (mbt/cube better, Castle-simu 38/40)
  double guided_step_px = 5.0;          // sample spacing along the projected line
  double guided_min_magnitude = 20.0;   // L1 Sobel magnitude a sample's maximum must reach
  double guided_min_support = 0.6;      // share of the samples that must find an edge
  double guided_max_distance_px = 4.0;  // only on passes at most this fine
  // Texture points on the model faces (KLT, texture_points.hpp), joined with the line points in
  // every refinement. A pose with at least texture_min_pose_points of them needs only 3 lines.
  TexturePointsConfig texture;
  int texture_min_pose_points = 20;
  // Points are followed only while accepted poses rest on fewer distinct lines than this (more
  // lines determine the pose alone, and the KLT is most of a frame's time).
  int texture_max_lines = 10;
  HypothesisConfig hypotheses;  // run when the prediction is poor (after predicted frames, or a refused attempt)
  // The start pose's uncertainty the programs give start() (rotation, and position relative to
  // the distance to the model origin).
  double start_rotation_std_rad = 0.01;
  double start_relative_position_std = 0.01;
  // The speed the vehicle may have at a (re)start, before two tracked poses give its velocity:
  // the gate of the first frames after a start admits this much motion (tracker.cpp).
  double start_velocity_std_mps = 10.0;
  // Gate and fuse the first pose after a (re)start with the filter's own velocity prior while that
  // admits it; the start gate only for a pose it refuses (tracker.cpp, usesStartGateFor()). Off:
  // the start gate always (the figures in docs/TRACKER.md).
  bool start_prefer_filter = false;

  // The distinct model lines a pose on edges alone needs when `visible_segments` are in view:
  // min_lines, or the share's count when larger, up to line_share_cap.
  int linesNeeded(std::size_t visible_segments) const;

  static ResectionOptions defaultResectionOptions();
  static EkfConfig defaultEkfConfig();
};

struct TrackInput {
  ConstImageU8 image;
  std::int64_t t_us = 0;
  // The autopilot's attitude (level_R_camera from its AHRS angles, geometry/level_frame.hpp), or
  // null. It drives the prediction, the attitude update, and the local vertical of the features.
  const Eigen::Matrix3d* level_R_camera_ahrs = nullptr;
  // A GPS fix of the camera centre at t_us (model frame, gpsFixFromLevel()), or null. Fused after
  // the prediction and before the frame's gate (chi-square gated itself: a fix far off is refused),
  // so it narrows the search, and bridges frames without model lines.
  const GpsFix* gps = nullptr;
};

struct TrackOutput {
  TrackStatus status = TrackStatus::kInit;
  Pose camera_T_model;
  // EKF pose covariance: [rotation (rad, left perturbation of camera_R_model), translation (m)].
  Matrix6d covariance = Matrix6d::Zero();
  int visible_lines = 0;     // visible model segments at the prediction
  int image_segments = 0;    // straight segments in the image
  int matched_segments = 0;  // image segments matched in the last pass
  int inlier_lines = 0;      // distinct model lines behind the accepted pose (0 when not accepted)
  double mahalanobis_ratio = 0.0;  // of the candidate against the prediction (> 1: rejected)
  Status stage_status = Status::kOk;  // the first stage error of this frame, if any
  // Why the frame's pose was not accepted (kOk when it was): the last pass's resection status,
  // kNotFound for too few matched lines, kDegenerate for a pose outside the covariance tolerance,
  // kDiverged for one outside the EKF's gate.
  Status rejection = Status::kOk;
  ResectionSummary resection;  // of the last P2L pass
  Pose candidate;              // the resections' pose, accepted or not (diagnostics, overlays)
  PoseStdDev std_dev;          // of the candidate pose (P2L)
  // Hypothesis search (run only when the prediction was poor): L2L tests, accepted ones, the
  // vertical lines' column shift, and whether the reported pose came from a hypothesis.
  int hypotheses_tested = 0;
  int hypotheses_accepted = 0;
  double shift_px = 0.0;
  bool from_hypothesis = false;
  int texture_points = 0;  // texture points followed into this frame (the refinement's P2P observations)
  int texture_added = 0;   // selected on this frame
  // The frame's GPS fix (TrackInput::gps): fused, or refused by its gate (test ratio > 1).
  bool gps_fused = false;
  bool gps_rejected = false;
  double gps_test_ratio = 0.0;
};

class Tracker {
 public:
  static std::size_t arenaBytes(const TrackerConfig& config, const Intrinsics& intrinsics);

  [[nodiscard]] Status init(const TrackerConfig& config, const Camera& camera, const SceneView& scene, Arena& arena);
  // (Re)starts tracking from a pose and its covariance (same parametrisation as TrackOutput's).
  [[nodiscard]] Status start(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& covariance);
  [[nodiscard]] Status track(const TrackInput& input, TrackOutput* out);

  bool started() const { return ekf_.initialized(); }
  const LineFeatureExtractor& features() const { return features_; }
  Span<const VisibleSegment> visibleSegments() const { return visible_.span(); }
  Span<const Segment2> projectedModel() const { return model_2d_.span(); }  // at the final pose
  Span<const LineMatch> matches() const { return matches_.span(); }
  // Extracted segments followed by the guided search's (what matches() index).
  Span<const LineSegment> segments() const { return segments_.span(); }
  const PoseEkf& ekf() const { return ekf_; }
  Span<const TexturePoint> texturePoints() const { return texture_.points(); }
  // A scene edge's learned contrast sign (edge_polarity.hpp; 0 unknown or polarity off).
  std::int8_t learnedPolarity(std::uint32_t edge) const { return polarity_.known(edge); }

 private:
  struct Candidate {
    Pose camera_T_model;
    ResectionResult p2l;
    int lines = 0;
    // Mean end-point variance with the map error over that without it: the P2L covariance over
    // this is what the image alone determines (the geometry test), see acceptable().
    double map_inflation = 1.0;
  };
  [[nodiscard]] Status predict(const TrackInput& input);
  [[nodiscard]] Status fuseGps(const TrackInput& input, TrackOutput* out);
  void anchorVelocity();
  void prepareStartGate(const TrackInput& input);
  bool usesStartGate(std::int64_t t_us) const;
  [[nodiscard]] Status fuseAccepted(std::int64_t t_us, const Pose& camera_T_model, const Matrix6d& cov, bool wide);
  bool usesStartGateFor(const Pose& camera_T_model, const Matrix6d& gate_cov) const;
  double predictedSigmaPx(const Pose& predicted) const;
  double searchDistancePx(const Pose& predicted) const;
  void projectModel(const Pose& camera_T_model);
  Span<const double> mapMatchDistances(const Pose& camera_T_model);
  Status solvePass(double distance_px, Candidate* candidate, TrackOutput* out);
  Status buildObservations(const Pose& camera_T_model, int* distinct_lines, double* map_inflation);
  Matrix6d measurementCovariance(const Candidate& candidate, double map_share) const;
  void guidedSearch(double distance_px);
  bool guidedSegment(const Segment2& model, double distance_px, LineSegment* out) const;
  void refineWithP2p(Candidate* candidate);
  Status attempt(const Pose& predicted, double first_distance_px, Candidate* candidate, TrackOutput* out);
  Status acceptable(const Candidate& candidate, TrackOutput* out) const;
  void searchHypotheses(const Pose& predicted, Candidate* candidate, TrackOutput* out);
  // tracker_texture.cpp
  static std::size_t textureArenaBytes(const TrackerConfig& config, const Intrinsics& intrinsics);
  [[nodiscard]] Status initTexture(Arena& arena);
  bool enoughLines(int lines) const;
  Span<const PointObservation> textureObservations() const;
  void trackTexture(const TrackInput& input, const Pose& predicted, TrackOutput* out);
  void finishTexture(ConstImageU8 image, const Pose* accepted, TrackOutput* out);
  // Edge polarity and the nearest-edge filter (tracker_polarity.cpp).
  static std::size_t polarityArenaBytes(const TrackerConfig& config);
  [[nodiscard]] Status initPolarity(Arena& arena);
  void framePolarities(ConstImageU8 image);
  MatchPolarity matchPolarity() const;
  void learnPolarities(const Pose& camera_T_model);
  void keepNearest();

  TrackerConfig config_;
  Camera camera_;
  SceneView scene_;
  LineFeatureExtractor features_;
  VisibleLines visible_lines_;
  P2lResection p2l_;
  P2pResection p2p_;
  PoseEkf ekf_;
  HypothesisSearch hypotheses_;
  TexturePoints texture_;
  ExternalVector<VisibleSegment> select_visible_;  // the visible-line pass at an accepted pose (selection)
  bool texture_frame_ready_ = false;               // this frame is in the KLT pyramids
  int frames_since_tracked_ = 0;
  // The velocity after a (re)start (tracker.cpp, anchorVelocity()): unknown until a pose is
  // tracked later than anchor_, the filter at the last tracked pose; start_gate_ is anchor_ with
  // start.velocity_std_mps predicted to this frame, for the gate and the update.
  bool velocity_known_ = false;
  PoseEkf anchor_;
  PoseEkf start_gate_;
  Pose last_tracked_;
  Matrix6d map_covariance_ = Matrix6d::Zero();  // the map's share of the last accepted pose's covariance
  ExternalVector<VisibleSegment> visible_;
  ExternalVector<Segment2> model_2d_;
  ExternalVector<Segment2> image_2d_;
  ExternalVector<LineSegment> segments_;
  Span<std::uint8_t> model_matched_;
  ExternalVector<LineMatch> matches_;
  ExternalVector<Line3> lines_;
  ExternalVector<LinePointObservation> points_;
  ExternalVector<LinePointEstimate> estimates_;
  ExternalVector<PointObservation> p2p_points_;
  Span<std::int32_t> line_of_model_;
  Span<double> model_distance_px_;
  Span<std::int32_t> model_count_;
  EdgePolarityMemory polarity_;
  Span<std::int8_t> image_polarity_;  // per image segment, this frame (polarity.enabled)
  Span<std::int8_t> model_polarity_;  // per visible segment, its edge's learned sign along its direction
  ExternalVector<LineMatch> learn_matches_;  // the matches polarities are learned from
  Span<std::int32_t> nearest_of_model_;      // per visible segment: keepNearestEdges' scratch  // per visible segment: image segments matched to it  // per visible segment: its map-error matching distance  // per visible segment: its index in lines_, or -1
  bool initialized_ = false;
};

// The sigma of one image point on a model line: its line-fit sigma and the map error the line
// shares with the other points on it. The map offset of a line is one error whatever number of
// segments it broke into, so each of its n points carries n times its variance (n independent
// points then weigh as much as one shared offset); weighing each segment's two points as a line
// of their own let a line broken into k pieces count k times (mapfix-track-floor, campus at the
// true pose: 1.33 m off, 0.82 m with the share; the map's own best pose there is 0.76 m off).
double linePointSigmaPx(double fit_sigma_px, double map_px, int points_on_line);

// The start covariance of a pose given by hand or by a ground truth file: rotation and position
// (relative to the distance to the model origin) from the config, plus the map error (a map off
// by sigma moves the pose that fits it by about sigma).
Matrix6d startCovariance(const TrackerConfig& config, const Pose& camera_T_model);

// The resections' pose covariance (delta = (dt, dw) in the camera frame, resection/types.hpp) in
// the EKF's pose-measurement parametrisation ([e_rot, e_trans], fuse/aid_sources.hpp).
Matrix6d resectionToEkfCovariance(const Pose& camera_T_model, const Matrix6d& resection_covariance);
Matrix6d ekfToResectionCovariance(const Pose& camera_T_model, const Matrix6d& ekf_covariance);

}  // namespace mapfix
