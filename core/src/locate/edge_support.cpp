#include "mapfix/locate/edge_support.hpp"

#include <Eigen/Geometry>
#include <algorithm>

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

// One pattern-search step of climbOutline: `from` turned about camera axis `axis` (0-2) by `delta`
// rad about its own centre, or moved along axis `axis` - 3 by delta x depth; taken (into *pose and
// *best) when the image shows more of it.
bool climbStep(PoseImageSupport& image, const Pose& from, int axis, double delta, double depth, Pose* pose,
               EdgeSupportScore* best) {
  Pose trial = from;  // a copy: `from` may be *pose
  if (axis < 3) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(delta, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
    trial = Pose(turn * from.rotation, turn * from.translation);  // same camera centre
  } else {
    trial.translation += delta * depth * Eigen::Vector3d::Unit(axis - 3);
  }
  EdgeSupportScore score;
  if (!image.support(trial, &score) || score.hits <= best->hits) return false;
  *pose = trial, *best = score;
  return true;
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
  const Status st = visible_.init(camera, config.visible, arena);
  if (!ok(st)) return st;
  const Span<VisibleSegment> storage = arena->allocate<VisibleSegment>(config.max_segments);
  if (storage.size() != config.max_segments) return Status::kCapacityExceeded;
  segments_.bind(storage);
  initialized_ = true;
  return Status::kOk;
}

Status EdgeSupport::score(const SceneView& scene, ImageView<const std::uint8_t> edges,
                          const Pose& camera_T_model, EdgeSupportScore* out) {
  *out = EdgeSupportScore();
  if (!initialized_ || !edges.valid()) return Status::kInvalidArgument;
  // A full buffer still scores what fits (a model the configuration was not sized for: raise
  // max_segments; the pieces kept are the first edges', whatever the pose).
  const Status visible = visible_.compute(scene, camera_T_model, &segments_);
  if (!ok(visible) && visible != Status::kCapacityExceeded) return visible;
  for (const VisibleSegment& s : segments_) {
    if ((s.uv[1] - s.uv[0]).norm() < config_.min_length_px) continue;
    const LineSupport walk =
        walkEdgeLine(edges, roundToPixel(s.uv[0].x(), edges.width), roundToPixel(s.uv[0].y(), edges.height),
                     roundToPixel(s.uv[1].x(), edges.width), roundToPixel(s.uv[1].y(), edges.height),
                     config_.end_margin_px);
    ++out->segments;
    out->samples += std::uint32_t(walk.samples);
    out->hits += std::uint32_t(walk.hits);
  }
  return Status::kOk;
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
  Pose pose = start;
  EdgeSupportScore best = start_score;
  constexpr int kMaxRoundsPerLevel = 4;  // each round moves at most one step per axis and sign
  double step = climb.step_rad;
  for (int level = 0; level < climb.levels; ++level, step *= 0.5) {
    for (int round = 0; round < kMaxRoundsPerLevel; ++round) {
      bool moved = false;
      for (int axis = 0; axis < 6; ++axis)
        for (const double sign : {1.0, -1.0})
          moved = climbStep(image, pose, axis, sign * step, climb.depth_m, &pose, &best) || moved;
      if (!moved) break;
    }
  }
  if (refined != nullptr) *refined = pose;
  return best;
}

}  // namespace mapfix
