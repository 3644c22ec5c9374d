#include "mapfix/locate/edge_support.hpp"

#include "mapfix/image/edge_line_check.hpp"

namespace mapfix {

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

}  // namespace mapfix
