#include "overlay.hpp"

#include <cstdlib>
#include <vector>

#include "mapfix/io/image_file.hpp"
#include "mapfix/io/overlay_canvas.hpp"

namespace mapfix::apps {

using io::Rgb;

bool writeOverlay(const std::string& path, ConstImageU8 image, const Tracker& tracker, const TrackOutput& result,
                  std::string* error) {
  io::OverlayCanvas canvas(image);
  // MAPFIX_OVERLAY_EDGES=1 adds the Canny edge pixels (dark cyan) under the segments, to tell a
  // missing edge from a segment the extractor dropped.
  if (std::getenv("MAPFIX_OVERLAY_EDGES") != nullptr) {
    const ImageView<std::uint8_t> edges = tracker.features().edges().edgeMap();
    for (int y = 0; y < edges.height; ++y) {
      for (int x = 0; x < edges.width; ++x) {
        if (edges.at(x, y) != 0) canvas.dot(Eigen::Vector2d(x, y), Rgb{0, 140, 140});
      }
    }
  }
  // The model first, so that the segments drawn over it show which of its lines were found.
  const Rgb model = result.status == TrackStatus::kTracked ? Rgb{255, 40, 40} : Rgb{255, 220, 0};
  for (const Segment2& s : tracker.projectedModel()) canvas.line(s.a, s.b, model);
  const Span<const LineSegment> segments = tracker.segments();  // extracted, then guided
  std::vector<bool> matched(segments.size(), false);
  for (const LineMatch& m : tracker.matches()) {
    if (m.image < segments.size()) matched[m.image] = true;
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    canvas.line(segments[i].p0, segments[i].p1, matched[i] ? Rgb{40, 230, 40} : Rgb{60, 120, 255});
  }
  return io::writeImage(path, canvas.image(), error);
}

}  // namespace mapfix::apps
