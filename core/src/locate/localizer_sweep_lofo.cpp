// Leave one frame out (LocalizerConfig::sweep_lofo_max_shift_m, docs/LOCALIZATION.md section 1): the
// all-frames resection of a sweep again without each frame that has control points. A wrong
// hypothesis's corners are the model corners near it, fitted within the map's error; when most of
// them are one frame's, that frame decides the position and the others do not confirm it.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mapfix/locate/localizer.hpp"

namespace mapfix {

// Moves frame `frame`'s points, lines and directions behind the others (std::partition: in place,
// no allocation; their order does not matter to the resection) and resects on the rest.
SweepPoseResult Localizer::resectWithout(const LocateQuery& query, std::uint32_t frame, std::size_t points,
                                         std::size_t directions, const SweepPoseOptions& options) {
  const auto other = [frame](const auto& o) { return o.frame != frame; };
  SweepControlPoint* p = sweep_points_.data();
  SweepLineObservation* l = sweep_lines_.data();
  SweepDirectionObservation* d = sweep_directions_.data();
  const std::size_t kept_points = std::size_t(std::partition(p, p + points, other) - p);
  const std::size_t kept_lines = std::size_t(std::partition(l, l + sweep_line_count_, other) - l);
  const std::size_t kept_directions =
      directions == 0 ? 0 : std::size_t(std::partition(d, d + directions, other) - d);
  SweepPoseResult failed;
  if (kept_points < 4) return failed;  // status kInvalidArgument: the rest cannot be resected
  return sweep_.solve(query.camera, Span<const SweepControlPoint>(p, kept_points), query.frames,
                      level_R_model_, best_.pose, options, Span<const SweepLineObservation>(l, kept_lines),
                      Span<const SweepDirectionObservation>(d, kept_directions));
}

// Sets result->lofo_shift_m and lofo_frames; false (and the reason) when one frame moves the centre
// more than sweep_lofo_max_shift_m or cannot be left out. Call after the frames' poses are copied
// out of sweep_ (each solve overwrites them).
bool Localizer::agreesWithoutEachFrame(const LocateQuery& query, const LevelPose& pose, std::size_t points,
                                       std::size_t directions, const SweepPoseOptions& options,
                                       LocateResult* result) {
  const Eigen::Vector3d centre = pose.centreModel(level_R_model_);
  double worst = 0.0;
  std::uint32_t frames = 0;
  for (std::uint32_t f = 0; f < query.frames.size(); ++f) {
    bool has_points = false;
    for (std::size_t i = 0; i < points && !has_points; ++i) has_points = sweep_points_[i].frame == f;
    if (!has_points) continue;
    ++frames;
    const SweepPoseResult r = resectWithout(query, f, points, directions, options);
    const double shift = ok(r.status) ? (r.pose.centreModel(level_R_model_) - centre).norm()
                                      : std::numeric_limits<double>::infinity();
    worst = std::max(worst, shift);
  }
  result->lofo_shift_m = worst;
  result->lofo_frames = frames;
  if (worst <= config_.sweep_lofo_max_shift_m) return true;
  result->reason = std::isinf(worst) ? "the position rests on one frame's corners"
                                     : "leaving one frame out moves the position";
  return false;
}

}  // namespace mapfix
