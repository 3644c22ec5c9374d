#include "mapfix/track/tracker_config.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace mapfix {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <ConfigValueKind K>
struct KindType;
template <> struct KindType<ConfigValueKind::kReal> { using type = double; };
template <> struct KindType<ConfigValueKind::kInteger> { using type = int; };
template <> struct KindType<ConfigValueKind::kSize> { using type = std::size_t; };
template <> struct KindType<ConfigValueKind::kU32> { using type = std::uint32_t; };
template <> struct KindType<ConfigValueKind::kBool> { using type = bool; };
template <> struct KindType<ConfigValueKind::kLoss> { using type = RobustLoss; };

// One table row; the static_assert keeps each key's kind true to its field's C++ type.
#define MAPFIX_KEY(NAME, KIND, SCALE, LO, HI, MEMBER, HELP)                                              \
  TrackerConfigKey {                                                                                      \
    NAME, ConfigValueKind::KIND, SCALE, LO, HI, HELP, [](TrackerConfig& c) -> void* {                    \
      static_assert(std::is_same<std::decay_t<decltype(c.MEMBER)>,                                        \
                                 KindType<ConfigValueKind::KIND>::type>::value, "key kind / field type"); \
      return &c.MEMBER;                                                                                   \
    }                                                                                                     \
  }

const TrackerConfigKey kKeys[] = {
    // Image stage (core/image, docs/IMAGE_PIPELINE.md).
    MAPFIX_KEY("canny.blur_radius", kInteger, 1, 0, 2, features.canny.blur_radius, "0: Sobel only, 1: sigma 0.71 px, 2: sigma 1.0 px"),
    MAPFIX_KEY("canny.low_threshold", kInteger, 1, 1, 4000, features.canny.low_threshold, "hysteresis low, L1 Sobel magnitude"),
    MAPFIX_KEY("canny.high_threshold", kInteger, 1, 1, 4000, features.canny.high_threshold, "hysteresis high (seeds), >= low"),
    MAPFIX_KEY("segments.min_piece_pixels", kInteger, 1, 2, 1000, features.segments.min_piece_pixels, "shortest straight chain piece kept"),
    MAPFIX_KEY("segments.split_tolerance_px", kReal, 1, 0.1, 10, features.segments.split_tolerance_px, "chain pixel to chord distance that splits a piece"),
    MAPFIX_KEY("segments.merge_angle_deg", kReal, 0, 0, 45, features.segments.merge_angle_sin, "pieces merged only when this parallel (stored as its sine)"),
    MAPFIX_KEY("segments.merge_offset_px", kReal, 1, 0, 20, features.segments.merge_offset_px, "end points this close to the other piece's line"),
    MAPFIX_KEY("segments.merge_gap_px", kReal, 1, 0, 200, features.segments.merge_gap_px, "and this close along it"),
    MAPFIX_KEY("segments.max_sigma_px", kReal, 1, 0.05, 10, features.segments.max_sigma_px, "merged groups straighter than this"),
    MAPFIX_KEY("segments.min_length_px", kReal, 1, 2, 4000, features.segments.check.min_length_px, "shortest output segment"),
    MAPFIX_KEY("segments.min_support", kReal, 1, 0, 1, features.segments.check.min_support, "share of the Bresenham walk on edge pixels"),
    MAPFIX_KEY("segments.max_gap_px", kInteger, 1, 0, 1000, features.segments.check.max_gap_px, "longest run of missing edge pixels"),
    MAPFIX_KEY("segments.max_segments", kInteger, 1, 16, 1 << 20, features.segments.max_segments, "capacity (sizes the arena)"),
    MAPFIX_KEY("segments.max_pieces", kInteger, 1, 16, 1 << 22, features.segments.max_pieces, "capacity (sizes the arena)"),
    MAPFIX_KEY("corners.max_distance_px", kReal, 1, 0, 50, features.corners.max_distance_px, "a segment may overshoot the other's line by this"),
    MAPFIX_KEY("corners.max_extension_px", kReal, 1, 0, 100, features.corners.max_extension_px, "or stop this short of it"),
    MAPFIX_KEY("features.max_slope_tan", kReal, 1, 0, 10, features.features.max_slope_tan, "line features: tangent of the allowed tilt off vertical / horizontal"),
    MAPFIX_KEY("features.min_length_px", kReal, 1, 2, 4000, features.features.check.min_length_px, "shortest line feature"),
    // Visible model lines (core/model, docs/MODEL.md).
    MAPFIX_KEY("visible.depth_scale", kReal, 1, 0.05, 1, visible.depth_scale, "depth-buffer resolution, fraction of the image's"),
    MAPFIX_KEY("visible.near_m", kReal, 1, 1e-6, 1e6, visible.near_m, "near clipping plane"),
    MAPFIX_KEY("visible.min_length_px", kReal, 1, 0, 4000, visible.min_length_px, "shorter visible pieces are dropped"),
    MAPFIX_KEY("visible.depth_tolerance", kReal, 1, 0, 1, visible.depth_tolerance, "hidden only when nearer by this fraction of 1/z"),
    MAPFIX_KEY("visible.require_front_face", kBool, 1, 0, 1, visible.require_front_face, "hide edges whose faces all turn away (open models)"),
    MAPFIX_KEY("visible.max_segments", kSize, 1, 1, 1 << 20, max_visible, "capacity of visible model segments"),
    // Matching (line_matcher.hpp) and refinement passes.
    MAPFIX_KEY("match.max_angle_deg", kReal, kDeg, 0, 45, match.max_angle_rad, "image segment to model line angle"),
    MAPFIX_KEY("match.min_overlap", kReal, 1, 0, 1, match.min_overlap, "share of the image segment inside the model segment"),
    MAPFIX_KEY("match.overlap_margin_px", kReal, 1, 0, 100, match.overlap_margin_px, "model segment extended by this at both ends"),
    MAPFIX_KEY("match.min_model_length_px", kReal, 1, 0, 4000, match.min_model_length_px, "shorter projected model segments are not matched"),
    MAPFIX_KEY("match.min_image_length_px", kReal, 1, 0, 4000, match.min_image_length_px, "shorter image segments are not matched"),
    MAPFIX_KEY("match.max_matches", kSize, 1, 1, 1 << 20, max_matches, "capacity of matched segments"),
    MAPFIX_KEY("pass.first_min_px", kReal, 1, 0.1, 1000, pass_distance_px[0], "first matching distance, at least"),
    MAPFIX_KEY("pass.second_px", kReal, 1, 0.1, 1000, pass_distance_px[1], "second pass distance (and the retry's first)"),
    MAPFIX_KEY("pass.third_px", kReal, 1, 0.1, 1000, pass_distance_px[2], "third pass distance"),
    MAPFIX_KEY("pass.max_search_px", kReal, 1, 0.1, 4000, max_search_px, "first matching distance, at most"),
    MAPFIX_KEY("pass.search_sigmas", kReal, 1, 0, 100, search_sigmas, "first distance = this many predicted pixel sigmas"),
    MAPFIX_KEY("p2l.min_point_sigma_px", kReal, 1, 0.01, 100, min_point_sigma_px, "floor on an end point's sigma"),
    MAPFIX_KEY("map.sigma_m", kReal, 1, 0, 100, map_sigma_m, "model vertex error per axis (0: exact CAD model)"),
    MAPFIX_KEY("map.fuse_share", kReal, 1, 0, 1, map_fuse_share, "share of the map error the filter's measurement noise carries"),
    MAPFIX_KEY("p2p.enabled", kBool, 1, 0, 1, refine_with_p2p, "finish with the point-to-point resection (seed step 5)"),
    MAPFIX_KEY("guided.enabled", kBool, 1, 0, 1, guided_search, "look for unmatched model lines along their normals in the gradient"),
    MAPFIX_KEY("guided.step_px", kReal, 1, 1, 100, guided_step_px, "sample spacing along the projected line"),
    MAPFIX_KEY("guided.min_magnitude", kReal, 1, 1, 4000, guided_min_magnitude, "L1 Sobel magnitude a sample's maximum must reach"),
    MAPFIX_KEY("guided.min_support", kReal, 1, 0.05, 1, guided_min_support, "share of the samples that must find an edge"),
    MAPFIX_KEY("guided.max_distance_px", kReal, 1, 0, 1000, guided_max_distance_px, "only on matching passes at most this fine"),
    MAPFIX_KEY("retry.from_last_tracked", kBool, 1, 0, 1, retry_from_last_tracked, "after predicted frames, also search from the last tracked pose"),
    MAPFIX_KEY("resection.loss", kLoss, 1, 0, 2, resection.loss, "robust loss of the resections"),
    MAPFIX_KEY("resection.robust_threshold", kReal, 1, 0.1, 100, resection.robust_threshold, "in sigmas of each observation"),
    MAPFIX_KEY("resection.max_iterations", kInteger, 1, 1, 10000, resection.max_iterations, "Gauss-Newton / LM iterations per solve"),
    // Acceptance.
    MAPFIX_KEY("accept.min_lines", kInteger, 1, 3, 1000, min_lines, "distinct model lines a pose needs"),
    MAPFIX_KEY("accept.max_relative_position_std", kReal, 1, 0, 10, max_relative_position_std, "camera-centre std dev over the distance"),
    MAPFIX_KEY("accept.max_rotation_std_deg", kReal, kDeg, 0, 180, max_rotation_std_rad, "largest rotation std dev"),
    // Texture points on the model faces (texture_points.hpp, image/klt.hpp).
    MAPFIX_KEY("klt.enabled", kBool, 1, 0, 1, texture.enabled, "track KLT texture points on the model faces and refine with them"),
    MAPFIX_KEY("klt.max_points", kInteger, 1, 1, 100000, texture.max_points, "capacity; a selection tops up to this many"),
    MAPFIX_KEY("klt.min_points", kInteger, 1, 0, 100000, texture.min_points, "select again when fewer survive, <= max_points"),
    MAPFIX_KEY("klt.min_distance_px", kReal, 1, 1, 1000, texture.min_distance_px, "selection grid cell (one new point per cell)"),
    MAPFIX_KEY("klt.edge_margin_px", kReal, 1, 0, 1000, texture.edge_margin_px, "distance kept from the projected face borders"),
    MAPFIX_KEY("klt.quality", kReal, 1, 0, 1, texture.quality, "corner score floor, share of the selection's best"),
    MAPFIX_KEY("klt.min_score", kReal, 1, 0, 1e6, texture.min_score, "corner score floor (Shi-Tomasi, grey^2 per pixel)"),
    MAPFIX_KEY("klt.max_face_angle_deg", kReal, kDeg, 0, 89, texture.max_face_angle_rad, "no points on faces seen more obliquely"),
    MAPFIX_KEY("klt.sigma_px", kReal, 1, 0.01, 100, texture.sigma_px, "image sigma of a texture point in the resections"),
    MAPFIX_KEY("klt.max_residual_px", kReal, 1, 0.1, 1000, texture.max_residual_px, "points this far from their projection at an accepted pose are dropped"),
    MAPFIX_KEY("klt.min_pose_points", kInteger, 1, 0, 100000, texture_min_pose_points, "with this many points a pose needs only 3 lines"),
    MAPFIX_KEY("klt.max_lines", kInteger, 1, 0, 100000, texture_max_lines, "points only while accepted poses rest on fewer lines"),
    MAPFIX_KEY("klt.levels", kInteger, 1, 1, 6, texture.klt.levels, "pyramid levels (1: the image only)"),
    MAPFIX_KEY("klt.window_radius", kInteger, 1, 1, 10, texture.klt.window_radius, "LK window (2 r + 1)^2 pixels"),
    MAPFIX_KEY("klt.max_iterations", kInteger, 1, 1, 100, texture.klt.max_iterations, "LK steps per level"),
    MAPFIX_KEY("klt.epsilon_px", kReal, 1, 1e-4, 10, texture.klt.epsilon_px, "LK stops below this step"),
    MAPFIX_KEY("klt.min_eigen", kReal, 1, 0, 1e6, texture.klt.min_eigen, "flat windows refused: smallest eigenvalue per pixel, grey^2"),
    MAPFIX_KEY("klt.max_fb_error_px", kReal, 1, 0, 100, texture.klt.max_fb_error_px, "forward-backward disagreement that drops a point"),
    MAPFIX_KEY("klt.max_window_residual", kReal, 1, 0, 255, texture.klt.max_residual, "mean absolute grey difference that drops a point"),
    // Hypothesis search (seed 6.1 step 2, 6.4).
    MAPFIX_KEY("hypothesis.enabled", kBool, 1, 0, 1, hypotheses.enabled, "search 2H+2V hypotheses when the prediction is poor"),
    MAPFIX_KEY("hypothesis.min_length_frac", kReal, 1, 0, 2, hypotheses.min_length_frac, "line length floor, fraction of the image width"),
    MAPFIX_KEY("hypothesis.min_separation_frac", kReal, 1, 0, 2, hypotheses.min_separation_frac, "pair separation floor, fraction of the width"),
    MAPFIX_KEY("hypothesis.relax_factor", kReal, 1, 0.01, 1, hypotheses.relax_factor, "floors multiplied by this while too few lines pass"),
    MAPFIX_KEY("hypothesis.min_length_floor_frac", kReal, 1, 0, 2, hypotheses.min_length_floor_frac, "length floor never relaxed below this"),
    MAPFIX_KEY("hypothesis.min_separation_floor_frac", kReal, 1, 0, 2, hypotheses.min_separation_floor_frac, "separation floor never relaxed below this"),
    MAPFIX_KEY("hypothesis.line_angle_deg", kReal, kDeg, 0, 45, hypotheses.line_angle_rad, "a line this near the image vertical / horizontal counts as one"),
    MAPFIX_KEY("hypothesis.max_lines_per_set", kInteger, 1, 2, 256, hypotheses.max_lines_per_set, "longest lines kept per set (4 sets)"),
    MAPFIX_KEY("hypothesis.max_hypotheses", kInteger, 1, 0, 100000, hypotheses.max_hypotheses, "L2L tests per frame"),
    MAPFIX_KEY("hypothesis.shift_bin_px", kReal, 1, 0.5, 100, hypotheses.shift_bin_px, "column histogram bin"),
    MAPFIX_KEY("hypothesis.max_shift_frac", kReal, 1, 0, 1, hypotheses.max_shift_frac, "largest horizontal shift searched, fraction of the width"),
    MAPFIX_KEY("hypothesis.pair_tolerance_frac", kReal, 1, 0, 2, hypotheses.pair_tolerance_frac, "paired verticals' column disagreement after the shift, fraction of the width"),
    MAPFIX_KEY("hypothesis.max_relative_position_std", kReal, 1, 0, 10, hypotheses.max_relative_position_std, "L2L covariance tolerance: camera-centre std dev over the distance"),
    MAPFIX_KEY("hypothesis.max_rotation_std_deg", kReal, kDeg, 0, 180, hypotheses.max_rotation_std_rad, "L2L covariance tolerance: rotation std dev"),
    MAPFIX_KEY("hypothesis.score_distance_px", kReal, 1, 0.1, 1000, hypotheses.score_distance_px, "model lines matched this near count for a hypothesis"),
    MAPFIX_KEY("hypothesis.seed", kU32, 1, 0, 4294967295.0, hypotheses.seed, "deterministic generator seed"),
    // EKF (core/fuse, docs/FUSION.md).
    MAPFIX_KEY("ekf.accel_noise_mps2", kReal, 1, 0, 1e4, ekf.accel_noise_mps2, "constant-velocity process noise, m/s^2/sqrt(Hz)"),
    MAPFIX_KEY("ekf.angular_accel_noise_radps2", kReal, 1, 0, 1e4, ekf.angular_accel_noise_radps2, "rad/s^2/sqrt(Hz)"),
    MAPFIX_KEY("ekf.attitude_increment_std_deg", kReal, kDeg, 0, 90, ekf.attitude_increment_std_rad, "per AHRS-driven prediction step"),
    MAPFIX_KEY("ekf.ahrs_tilt_std_deg", kReal, kDeg, 0.001, 90, ekf.ahrs_tilt_std_rad, "AHRS roll / pitch noise"),
    MAPFIX_KEY("ekf.ahrs_yaw_std_deg", kReal, kDeg, 0.001, 180, ekf.ahrs_yaw_std_rad, "AHRS relative yaw noise"),
    MAPFIX_KEY("ekf.ahrs_correlation_s", kReal, 1, 0, 1e4, ekf.ahrs_correlation_s, "AHRS error correlation time (0: white)"),
    MAPFIX_KEY("ekf.velocity_decay_s", kReal, 1, 0, 1e6, ekf.velocity_decay_s, "velocity relaxes to 0 with this time constant (0: constant velocity)"),
    MAPFIX_KEY("ekf.init_velocity_std_mps", kReal, 1, 0, 1e4, ekf.init_velocity_std_mps, "start velocity uncertainty"),
    MAPFIX_KEY("ekf.init_rate_std_radps", kReal, 1, 0, 1e4, ekf.init_rate_std_radps, "start body-rate uncertainty"),
    MAPFIX_KEY("ekf.gate_probability", kReal, 1, 0.5, 0.999999, ekf.gate_probability, "chi-square gate of pose hypotheses"),
    MAPFIX_KEY("ekf.lost_position_std_m", kReal, 1, 1e-6, 1e6, ekf.lost_position_std_m, "lost past this position std dev"),
    MAPFIX_KEY("ekf.lost_attitude_std_deg", kReal, kDeg, 1e-3, 180, ekf.lost_attitude_std_rad, "or past this attitude std dev"),
    MAPFIX_KEY("start.rotation_std_deg", kReal, kDeg, 1e-4, 90, start_rotation_std_rad, "uncertainty of --init-pose's rotation"),
    MAPFIX_KEY("start.relative_position_std", kReal, 1, 1e-6, 10, start_relative_position_std, "of its position, over its distance"),
    MAPFIX_KEY("start.velocity_std_mps", kReal, 1, 1e-3, 1000, start_velocity_std_mps, "speed admitted after a (re)start, until two poses give the velocity"),
};

#undef MAPFIX_KEY

bool isWhole(double v) { return std::floor(v) == v; }

}  // namespace

Span<const TrackerConfigKey> trackerConfigKeys() { return Span<const TrackerConfigKey>(kKeys); }

const TrackerConfigKey* findTrackerConfigKey(const char* name) {
  for (const TrackerConfigKey& k : kKeys) {
    if (std::strcmp(k.name, name) == 0) return &k;
  }
  return nullptr;
}

// scale 0 marks an angle stored as its sine (segments.merge_angle_deg).
Status setTrackerConfigValue(TrackerConfig* config, const TrackerConfigKey& key, double value) {
  if (!std::isfinite(value) || value < key.min || value > key.max) return Status::kInvalidArgument;
  if (key.kind != ConfigValueKind::kReal && !isWhole(value)) return Status::kInvalidArgument;
  void* field = key.field(*config);
  switch (key.kind) {
    case ConfigValueKind::kReal:
      *static_cast<double*>(field) = key.scale == 0 ? std::sin(value * kDeg) : value * key.scale;
      break;
    case ConfigValueKind::kInteger: *static_cast<int*>(field) = int(value); break;
    case ConfigValueKind::kSize: *static_cast<std::size_t*>(field) = std::size_t(value); break;
    case ConfigValueKind::kU32: *static_cast<std::uint32_t*>(field) = std::uint32_t(value); break;
    case ConfigValueKind::kBool: *static_cast<bool*>(field) = value != 0; break;
    case ConfigValueKind::kLoss: *static_cast<RobustLoss*>(field) = RobustLoss(int(value)); break;
  }
  return Status::kOk;
}

double trackerConfigValue(const TrackerConfig& config, const TrackerConfigKey& key) {
  TrackerConfig copy = config;  // the table's accessors take a mutable config
  const void* field = key.field(copy);
  switch (key.kind) {
    case ConfigValueKind::kReal: {
      const double v = *static_cast<const double*>(field);
      return key.scale == 0 ? std::asin(v) / kDeg : v / key.scale;
    }
    case ConfigValueKind::kInteger: return *static_cast<const int*>(field);
    case ConfigValueKind::kSize: return double(*static_cast<const std::size_t*>(field));
    case ConfigValueKind::kU32: return *static_cast<const std::uint32_t*>(field);
    case ConfigValueKind::kBool: return *static_cast<const bool*>(field) ? 1 : 0;
    case ConfigValueKind::kLoss: return int(*static_cast<const RobustLoss*>(field));
  }
  return 0;
}

Status validateTrackerConfig(const TrackerConfig& c, const char** which) {
  const char* bad = nullptr;
  if (c.features.canny.low_threshold > c.features.canny.high_threshold) bad = "canny.high_threshold";
  else if (c.pass_distance_px[1] > c.max_search_px) bad = "pass.second_px";
  else if (c.pass_distance_px[2] > c.pass_distance_px[1]) bad = "pass.third_px";
  else if (c.pass_distance_px[0] > c.max_search_px) bad = "pass.max_search_px";
  else if (c.hypotheses.min_length_floor_frac > c.hypotheses.min_length_frac) bad = "hypothesis.min_length_floor_frac";
  else if (c.hypotheses.min_separation_floor_frac > c.hypotheses.min_separation_frac) bad = "hypothesis.min_separation_floor_frac";
  else if (c.texture.min_points > c.texture.max_points) bad = "klt.min_points";
  if (which != nullptr) *which = bad;
  return bad == nullptr ? Status::kOk : Status::kInvalidArgument;
}

}  // namespace mapfix
