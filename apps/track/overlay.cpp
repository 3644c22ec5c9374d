#include "overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "mapfix/io/image_file.hpp"

namespace mapfix::apps {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

class Canvas {
 public:
  explicit Canvas(ConstImageU8 grey) : image_() {
    image_.width = grey.width;
    image_.height = grey.height;
    image_.channels = 3;
    image_.maxval = 255;
    image_.samples.resize(image_.sampleCount());
    for (int y = 0; y < grey.height; ++y) {
      for (int x = 0; x < grey.width; ++x) {
        const std::uint16_t v = std::uint16_t(grey.at(x, y) / 2 + 40);  // dimmed so lines stand out
        for (int c = 0; c < 3; ++c) image_.samples[(std::size_t(y) * std::size_t(grey.width) + std::size_t(x)) * 3 + std::size_t(c)] = v;
      }
    }
  }
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb colour) {
    const double len = (b - a).norm();
    const int steps = std::max(1, int(std::ceil(len)));
    for (int i = 0; i <= steps; ++i) dot(a + (b - a) * (double(i) / steps), colour);
  }
  const io::Image& image() const { return image_; }

 private:
  void dot(const Eigen::Vector2d& p, Rgb c) {
    const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    const std::size_t i = (std::size_t(y) * std::size_t(image_.width) + std::size_t(x)) * 3;
    image_.samples[i] = c.r;
    image_.samples[i + 1] = c.g;
    image_.samples[i + 2] = c.b;
  }
  io::Image image_;
};

}  // namespace

bool writeOverlay(const std::string& path, ConstImageU8 image, const Tracker& tracker, const TrackOutput& result,
                  std::string* error) {
  Canvas canvas(image);
  // MAPFIX_OVERLAY_EDGES=1 adds the Canny edge pixels (dark cyan) under the segments, to tell a
  // missing edge from a segment the extractor dropped.
  if (std::getenv("MAPFIX_OVERLAY_EDGES") != nullptr) {
    const ImageView<std::uint8_t> edges = tracker.features().edges().edgeMap();
    for (int y = 0; y < edges.height; ++y) {
      for (int x = 0; x < edges.width; ++x) {
        if (edges.at(x, y) != 0) canvas.line(Eigen::Vector2d(x, y), Eigen::Vector2d(x, y), Rgb{0, 140, 140});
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
