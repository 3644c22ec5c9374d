// The tracker's texture points (texture_points.hpp): sizing, the per-frame KLT step before the
// refinement, and pruning / selection after it. Kept apart from tracker.cpp so that file stays
// the pipeline.
#include <algorithm>
#include <cmath>

#include "mapfix/track/tracker.hpp"

namespace mapfix {

std::size_t Tracker::textureArenaBytes(const TrackerConfig& c, const Intrinsics& k) {
  if (!c.texture.enabled) return 0;
  return TexturePoints::arenaBytes(c.texture, k, c.visible) + c.max_visible * sizeof(VisibleSegment) + 64;
}

Status Tracker::initTexture(Arena& arena) {
  if (!config_.texture.enabled) return Status::kOk;
  const Status s = texture_.init(config_.texture, camera_, config_.visible, arena);
  if (!ok(s)) return s;
  select_visible_.bind(arena.allocate<VisibleSegment>(config_.max_visible));
  return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
}

int TrackerConfig::linesNeeded(std::size_t visible_segments) const {
  const int by_share = std::min(line_share_cap, int(std::ceil(min_line_share * double(visible_segments))));
  return std::max(min_lines, by_share);
}

// Texture points fix the pose together with fewer lines than edges alone need.
bool Tracker::enoughLines(int lines) const {
  if (lines >= config_.linesNeeded(visible_.size())) return true;
  return config_.texture.enabled && lines >= 3 && int(textureObservations().size()) >= config_.texture_min_pose_points;
}

Span<const PointObservation> Tracker::textureObservations() const {
  return config_.texture.enabled ? texture_.observations() : Span<const PointObservation>();
}

// Before the refinement: follow the points into this frame. The prediction is a good guess only
// while tracking goes on; after predicted frames the points' last image positions are better.
// With no live point (the lines alone determine the pose) the frame's pyramid is not built: it
// is most of the KLT's time, and finishTexture() builds it if a selection needs it.
void Tracker::trackTexture(const TrackInput& input, const Pose& predicted, TrackOutput* out) {
  texture_frame_ready_ = false;
  if (!config_.texture.enabled || texture_.points().empty()) return;
  texture_.track(input.image, predicted, frames_since_tracked_ == 0, visible_lines_, scene_);
  texture_frame_ready_ = true;
  out->texture_points = int(texture_.observations().size());
}

// After the frame: at an accepted pose drop the points it does not explain and select new ones
// when too few are left (the visible-line pass again, for the depth buffer at that pose); a lost
// track forgets them. A pose that rests on klt.max_lines distinct lines or more needs no points:
// they are dropped and not followed until the lines weaken (Castle-simu: 12-17 lines on every
// frame, and the points cost ~0.9 ms a frame there; mbt/cube: 4-9 lines, points on every frame).
void Tracker::finishTexture(ConstImageU8 image, const Pose* accepted, TrackOutput* out) {
  if (!config_.texture.enabled) return;
  if (ekf_.isLost() || (accepted != nullptr && out->inlier_lines >= config_.texture_max_lines)) {
    texture_.reset();
    return;
  }
  if (accepted == nullptr) return;
  (void)texture_.prune(*accepted);
  if (!texture_.needsSelection()) return;
  if (!texture_frame_ready_) texture_.setFrame(image);
  // A full segment list still comes with the whole depth buffer, which is all the selection reads.
  if (visible_lines_.compute(scene_, *accepted, &select_visible_) == Status::kInvalidArgument) return;
  out->texture_added = texture_.select(*accepted, visible_lines_, scene_);
}

}  // namespace mapfix
