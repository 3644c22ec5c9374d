#include "locate_overlay.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "mapfix/io/overlay_canvas.hpp"

namespace mapfix::apps {

using io::Rgb;

namespace {

constexpr Rgb kLeftLine{50, 90, 255}, kRightLine{255, 60, 230};
constexpr Rgb kFound{40, 230, 40}, kHypothesis{255, 220, 0}, kMissing{255, 40, 40}, kRival{0, 235, 235};

// The model line's image under `camera_T_model`; false when an end is behind the camera.
bool projectLine(const Camera& camera, const Pose& camera_T_model, const DbLine& line, Eigen::Vector2d* top,
                 Eigen::Vector2d* bottom) {
  const Eigen::Vector3d a(line.top_model[0], line.top_model[1], line.top_model[2]);
  const Eigen::Vector3d b(line.bottom_model[0], line.bottom_model[1], line.bottom_model[2]);
  return camera.project(camera_T_model.apply(a), top) && camera.project(camera_T_model.apply(b), bottom);
}

bool insideImage(const Intrinsics& k, const Eigen::Vector2d& p) {
  return p.x() >= 0 && p.y() >= 0 && p.x() < k.width && p.y() < k.height;
}

// The query's lines of this frame: a sweep's before the merge (their pixels are this frame's).
void drawQueryLines(const LocateQuery& query, std::uint32_t frame, io::OverlayCanvas* canvas) {
  const Span<const QueryLine> lines = query.frame_lines.empty() ? query.lines : query.frame_lines;
  for (const QueryLine& l : lines) {
    if (l.frame == frame)
      canvas->line(l.top_px, l.bottom_px, l.side == VlfSide::kLeft ? kLeftLine : kRightLine);
  }
}

std::uint64_t edgeKey(const DbLine& line) { return (std::uint64_t(line.edge) << 1) | (line.side & 1u); }

Eigen::Vector3d viewCentre(const DbView& view) {
  const double* p = view.camera_T_model;  // row-major [R | t]
  const Eigen::Matrix3d R =
      (Eigen::Matrix3d() << p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10]).finished();
  return -R.transpose() * Eigen::Vector3d(p[3], p[7], p[11]);
}

// The lines the localizer expected of the hypothesis (core/src/locate/localizer_nearby.hpp): its
// view's, and those of the views within the verification radius of its centre.
template <typename Visit>
void forEachNearbyLine(const LocateDb& db, std::uint32_t view, const Eigen::Vector3d& centre, double radius_m,
                       Visit visit) {
  for (std::uint32_t w = 0; w < db.views.size(); ++w) {
    if (w != view && !(radius_m > 0 && (viewCentre(db.views[w]) - centre).norm() < radius_m)) continue;
    for (const DbLine& line : db.viewLines(w)) visit(line);
  }
}

// The model lines a hypothesis (`view`, level pose `level`) expects with both ends in the frame,
// drawn at `pose` in `colour`, but for those whose (edge, side) is in *drawn (which gets theirs).
void drawExpectedLines(const LocateDb& db, const io::FrameLocator& locator, std::uint32_t view,
                       const LevelPose& level, const Pose& pose, Rgb colour,
                       std::vector<std::uint64_t>* drawn, io::OverlayCanvas* canvas) {
  if (view >= db.views.size()) return;
  const Camera& camera = locator.query().camera;
  const Eigen::Vector3d centre = level.centreModel(locator.localizer().levelRModel());
  forEachNearbyLine(db, view, centre, locator.localizer().verifyRadius(locator.query().kind),
                    [&](const DbLine& line) {
                      if (std::find(drawn->begin(), drawn->end(), edgeKey(line)) != drawn->end()) return;
                      drawn->push_back(edgeKey(line));
                      Eigen::Vector2d top, bottom;
                      if (projectLine(camera, pose, line, &top, &bottom) &&
                          insideImage(camera.intrinsics(), top) && insideImage(camera.intrinsics(), bottom))
                        canvas->line(top, bottom, colour);
                    });
}

// The expected model lines no query line matched (`kMissing`), then over them the matched ones
// (`found`: a fold's other side, expected and missed, lies under its found one). Lines of one
// model edge and side seen from several views count once.
void drawModelLines(const LocateDb& db, const LocateResult& result, const io::FrameLocator& locator,
                    const Pose& pose, Rgb found, io::OverlayCanvas* canvas) {
  std::vector<std::uint64_t> drawn;
  for (const LineCorrespondence& m : result.inlier_matches) {
    if (m.line < db.lines.size()) drawn.push_back(edgeKey(db.lines[m.line]));
  }
  drawExpectedLines(db, locator, result.view, result.level_pose, pose, kMissing, &drawn, canvas);
  Eigen::Vector2d top, bottom;
  for (const LineCorrespondence& m : result.inlier_matches) {
    if (m.line < db.lines.size() &&
        projectLine(locator.query().camera, pose, db.lines[m.line], &top, &bottom))
      canvas->line(top, bottom, found);
  }
}

// A refused frame's runner-up (the rival the ambiguity rule weighed): its expected lines at its
// pose, under the best's (the result keeps no matches of it).
void drawRival(const LocateDb& db, const LocateResult& result, const io::FrameLocator& locator,
               const Eigen::Matrix3d& camera_R_level, io::OverlayCanvas* canvas) {
  if (result.runner_up == 0) return;
  const Pose at = result.runner_up_pose.cameraTModel(locator.localizer().levelRModel(), camera_R_level);
  std::vector<std::uint64_t> drawn;
  drawExpectedLines(db, locator, result.runner_up_view, result.runner_up_pose, at, kRival, &drawn, canvas);
}

}  // namespace

bool prepareOverlayDir(const std::string& dir, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    *error = "--overlay " + dir + ": not a directory that can be made" + (ec ? ": " + ec.message() : "");
    return false;
  }
  const std::string probe = dir + "/.mapfix-locate-probe";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) {
    *error = "--overlay " + dir + ": cannot write files there";
    return false;
  }
  std::fclose(f);
  std::remove(probe.c_str());
  return true;
}

bool writeLocateOverlay(const std::string& path, ConstImageU8 image, std::uint32_t frame,
                        const io::FrameLocator& locator, const LocateDb& db, const io::LocateOutcome& outcome,
                        const Pose* pose, std::string* error) {
  io::OverlayCanvas canvas(image);
  const LocateResult& result = outcome.result;
  const LocateQuery& query = locator.query();
  // The query's lines under the model's: those left in blue or magenta are what no model line explains.
  drawQueryLines(query, frame, &canvas);
  // expected > 0: the localizer kept a best hypothesis (its view, level pose and matches), even
  // when it then refused it ("too few lines", "ambiguous", "position not fixed").
  const bool hypothesis = result.expected > 0 && frame < query.frames.size();
  if (pose != nullptr) {
    drawModelLines(db, result, locator, *pose, kFound, &canvas);
  } else if (hypothesis) {
    const Eigen::Matrix3d& camera_R_level = query.frames[frame].camera_R_level;
    drawRival(db, result, locator, camera_R_level, &canvas);
    const Pose at = result.level_pose.cameraTModel(locator.localizer().levelRModel(), camera_R_level);
    drawModelLines(db, result, locator, at, kHypothesis, &canvas);
  }
  canvas.border(4, pose != nullptr ? kFound : hypothesis ? kHypothesis : kMissing);
  return io::writeImage(path, canvas.image(), error);
}

}  // namespace mapfix::apps
