#include "mapfix/locate/edge_support.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mapfix/image/edge_line_check.hpp"

namespace mapfix {

namespace {

// Pieces of the hidden-line test are exact points of their model edge, as database lines are:
// collinear within rounding. Further than this from the line is another edge.
constexpr double kCollinearM = 1e-6;

// The length of `piece` that lies along the line a-b within it (0 when not collinear).
double overlapAlong(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const VisibleSegment& piece) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (length <= 0) return 0.0;
  const Eigen::Vector3d u = d / length;
  double t[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d r = piece.p_model[k] - a;
    t[k] = r.dot(u);
    if ((r - t[k] * u).norm() > kCollinearM) return 0.0;
  }
  const double lo = std::max(0.0, std::min(t[0], t[1])), hi = std::min(length, std::max(t[0], t[1]));
  return std::max(0.0, hi - lo);
}

// Clips the segment a-b to [0, high.x] x [0, high.y] (Liang-Barsky); false when none of it is inside.
bool clipToBox(const Eigen::Vector2d& high, Eigen::Vector2d* a, Eigen::Vector2d* b) {
  const Eigen::Vector2d d = *b - *a;
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 2; ++k) {
    const double lo = -(*a)[k], hi = high[k] - (*a)[k];  // d[k] * t must lie in [lo, hi]
    if (d[k] == 0.0) {
      if (lo > 0.0 || hi < 0.0) return false;
      continue;
    }
    double ta = lo / d[k], tb = hi / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d start = *a;
  *a = start + t0 * d, *b = start + t1 * d;
  return true;
}

// The climb's order: closeness then hits (all closeness 0 when the image grades nothing), or hits
// then closeness on the polish.
bool climbsPast(const EdgeSupportScore& a, const EdgeSupportScore& b, bool by_hits) {
  if (by_hits) return a.hits != b.hits ? a.hits > b.hits : a.closeness > b.closeness;
  return a.closeness != b.closeness ? a.closeness > b.closeness : a.hits > b.hits;
}

// climbOutline's state: the pose climbed (its score) and the most hits met on the way.
struct ClimbState {
  Pose pose, most_pose;
  EdgeSupportScore climbed, most;
  bool by_hits = false;
};

// `from` turned by `delta` rad about camera axis `axis` (0-2) through its own centre, moved along
// axis `axis` - 3 (3-5) by delta x depth, or orbited about axis `axis` - 6 (6-7) through the point
// `depth` ahead by orbit_ratio x delta.
Pose climbTrial(const Pose& from, int axis, double delta, const OutlineClimb& climb) {
  if (axis >= 3 && axis < 6) {
    Pose moved = from;
    moved.translation += delta * climb.depth_m * Eigen::Vector3d::Unit(axis - 3);
    return moved;
  }
  const bool orbit = axis >= 6;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(orbit ? climb.orbit_ratio * delta : delta,
                                                 Eigen::Vector3d::Unit(orbit ? axis - 6 : axis))
                                   .toRotationMatrix();
  const Eigen::Vector3d pivot(0.0, 0.0, orbit ? climb.depth_m : 0.0);  // camera coordinates
  return Pose(turn * from.rotation, turn * (from.translation - pivot) + pivot);
}

// One pattern-search step of climbOutline: taken when the trial climbs past the pose.
bool climbStep(PoseImageSupport& image, int axis, double delta, const OutlineClimb& climb,
               ClimbState* state) {
  const Pose trial = climbTrial(state->pose, axis, delta, climb);
  EdgeSupportScore score;
  if (!image.gradedSupport(trial, &score)) return false;
  if (score.hits > state->most.hits) state->most = score, state->most_pose = trial;
  if (!climbsPast(score, state->climbed, state->by_hits)) return false;
  state->pose = trial, state->climbed = score;
  return true;
}

// One step size of climbOutline: rounds over every axis and sign until none moves the pose.
void climbLevel(PoseImageSupport& image, double step, bool orbits, const OutlineClimb& climb,
                ClimbState* state) {
  constexpr int kMaxRounds = 4;  // each round moves at most one step per axis and sign
  const int axes = orbits ? 8 : 6;
  for (int round = 0; round < kMaxRounds; ++round) {
    bool moved = false;
    for (int axis = 0; axis < axes; ++axis)
      for (const double sign : {1.0, -1.0})
        moved = climbStep(image, axis, sign * step, climb, state) || moved;
    if (!moved) return;
  }
}

}  // namespace

std::size_t EdgeSupport::arenaBytes(const Intrinsics& intrinsics, const EdgeSupportConfig& config) {
  return VisibleLines::arenaBytes(intrinsics, config.visible) + config.max_segments * sizeof(VisibleSegment) +
         2 * alignof(std::max_align_t);
}

Status EdgeSupport::init(const Camera& camera, const EdgeSupportConfig& config, Arena* arena) {
  if (arena == nullptr || config.max_segments == 0 || config.end_margin_px < 0)
    return Status::kInvalidArgument;
  config_ = config;
  camera_ = camera;
  scored_ = false;
  const Status st = visible_.init(camera, config.visible, arena);
  if (!ok(st)) return st;
  const Span<VisibleSegment> storage = arena->allocate<VisibleSegment>(config.max_segments);
  if (storage.size() != config.max_segments) return Status::kCapacityExceeded;
  segments_.bind(storage);
  initialized_ = true;
  return Status::kOk;
}

Status EdgeSupport::score(const SceneView& scene, ImageView<const std::uint8_t> edges,
                          const Pose& camera_T_model, EdgeSupportScore* out, bool graded) {
  *out = EdgeSupportScore();
  if (!initialized_ || !edges.valid()) return Status::kInvalidArgument;
  // A full buffer still scores what fits (a model the configuration was not sized for: raise
  // max_segments; the pieces kept are the first edges', whatever the pose).
  scored_ = false;
  const Status visible = visible_.compute(scene, camera_T_model, &segments_);
  if (!ok(visible) && visible != Status::kCapacityExceeded) return visible;
  scored_ = true;
  for (const VisibleSegment& s : segments_) walk(edges, s.uv[0], s.uv[1], graded, out);
  return Status::kOk;
}

Status EdgeSupport::rescore(ImageView<const std::uint8_t> edges, const Pose& camera_T_model,
                            EdgeSupportScore* out, bool graded) const {
  *out = EdgeSupportScore();
  if (!scored_ || !edges.valid()) return Status::kInvalidArgument;
  const Eigen::Vector2d high(edges.width - 1, edges.height - 1);
  for (const VisibleSegment& s : segments_) {
    Eigen::Vector2d a, b;
    if (!camera_.project(camera_T_model.apply(s.p_model[0]), &a, config_.visible.near_m) ||
        !camera_.project(camera_T_model.apply(s.p_model[1]), &b, config_.visible.near_m))
      continue;
    if (clipToBox(high, &a, &b)) walk(edges, a, b, graded, out);
  }
  return Status::kOk;
}

void EdgeSupport::walk(ImageView<const std::uint8_t> edges, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b, bool graded, EdgeSupportScore* out) const {
  if ((b - a).norm() < config_.min_length_px) return;
  const int x0 = roundToPixel(a.x(), edges.width), y0 = roundToPixel(a.y(), edges.height);
  const int x1 = roundToPixel(b.x(), edges.width), y1 = roundToPixel(b.y(), edges.height);
  ++out->segments;
  if (graded) {
    const GradedLineSupport line =
        gradeEdgeLine(edges, x0, y0, x1, y1, config_.end_margin_px, config_.graded_radius_px);
    out->samples += std::uint32_t(line.samples);
    out->hits += std::uint32_t(line.hits);
    out->closeness += line.closeness;
  } else {
    const LineSupport line = walkEdgeLine(edges, x0, y0, x1, y1, config_.end_margin_px);
    out->samples += std::uint32_t(line.samples);
    out->hits += std::uint32_t(line.hits);
  }
}

// Every matched line against every visible piece: a few tens of lines by a few hundred pieces.
// Pieces of one edge never overlap (the hidden-line test emits disjoint runs), so their overlaps add.
Status EdgeSupport::matchedVisibility(const SceneView& scene, const Pose& camera_T_model,
                                      Span<const DbLine> lines, Span<const LineCorrespondence> matches,
                                      MatchedVisibility* out) {
  *out = MatchedVisibility();
  if (!initialized_) return Status::kInvalidArgument;
  const Status visible = visible_.compute(scene, camera_T_model, &segments_);
  if (!ok(visible) && visible != Status::kCapacityExceeded) return visible;
  for (const LineCorrespondence& match : matches) {
    if (match.line >= lines.size()) return Status::kInvalidArgument;
    const DbLine& line = lines[match.line];
    const Eigen::Vector3d a = Eigen::Map<const Eigen::Vector3d>(line.top_model),
                          b = Eigen::Map<const Eigen::Vector3d>(line.bottom_model);
    double seen = 0.0;
    for (const VisibleSegment& piece : segments_) seen += overlapAlong(a, b, piece);
    const double length = (b - a).norm();
    ++out->lines;
    out->seen_lines += seen > 0 ? 1u : 0u;
    out->length_m += length;
    out->visible_m += std::min(seen, length);
  }
  return Status::kOk;
}

EdgeSupportScore climbOutline(PoseImageSupport& image, const Pose& start, const EdgeSupportScore& start_score,
                              const OutlineClimb& climb, Pose* refined) {
  image.beginClimb(start);
  ClimbState state{start, start, start_score, start_score};
  // The start's own graded score (start_score may be ungraded); unknown: the climb goes by hits.
  EdgeSupportScore graded;
  if (image.gradedSupport(start, &graded)) state.climbed = state.most = graded;
  // The graded levels, then the finest step once more on the 1-pixel band itself from the most hits
  // met: the graded score finds the outline's basin, but its 4-pixel reach blurs the last pixels
  // (the box of test_edge_support.cpp, every trial rendered: 0.88 of its outline after three graded
  // levels, 0.997 after the polish).
  for (int level = 0; level <= climb.levels; ++level) {
    const bool polish = level == climb.levels;
    if (polish) {
      state.by_hits = true;
      state.pose = state.most_pose, state.climbed = state.most;
    }
    const double step = std::ldexp(climb.step_rad, -std::max(0, std::min(level, climb.levels - 1)));
    // Orbits on the coarsest level only: they undo a yaw error of degrees; finer steps polish.
    climbLevel(image, step, climb.orbit_ratio > 0 && level == 0, climb, &state);
  }
  image.endClimb();
  // The trials may have been scored on the start's visible pieces: the pose kept is rendered afresh.
  EdgeSupportScore fresh;
  const bool better = !samePose(state.most_pose, start) && image.support(state.most_pose, &fresh) &&
                      fresh.hits > start_score.hits;
  if (refined != nullptr) *refined = better ? state.most_pose : start;
  return better ? fresh : start_score;
}

}  // namespace mapfix
