#include "mapfix/io/overlay_canvas.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix::io {

OverlayCanvas::OverlayCanvas(ConstImageU8 grey, bool dim) {
  image_.width = grey.width;
  image_.height = grey.height;
  image_.channels = 3;
  image_.maxval = 255;
  image_.samples.resize(image_.sampleCount());
  std::size_t i = 0;
  for (int y = 0; y < grey.height; ++y) {
    for (int x = 0; x < grey.width; ++x) {
      const std::uint16_t v = dim ? std::uint16_t(grey.at(x, y) / 2 + 40) : std::uint16_t(grey.at(x, y));
      for (int c = 0; c < 3; ++c) image_.samples[i++] = v;
    }
  }
}

void OverlayCanvas::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb colour) {
  // One dot per pixel along the longer axis, so that no pixel of the line is skipped.
  const int steps = std::max(1, int(std::ceil((b - a).cwiseAbs().maxCoeff())));
  for (int i = 0; i <= steps; ++i) dot(a + (b - a) * (double(i) / steps), colour);
}

void OverlayCanvas::dot(const Eigen::Vector2d& p, Rgb colour) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
  set(int(std::lround(p.x())), int(std::lround(p.y())), colour);
}

void OverlayCanvas::border(int width, Rgb colour) {
  for (int y = 0; y < image_.height; ++y) {
    for (int x = 0; x < image_.width; ++x) {
      const bool edge = x < width || y < width || x >= image_.width - width || y >= image_.height - width;
      if (edge) set(x, y, colour);
    }
  }
}

void OverlayCanvas::set(int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
  const std::size_t i = (std::size_t(y) * std::size_t(image_.width) + std::size_t(x)) * 3;
  image_.samples[i] = colour.r;
  image_.samples[i + 1] = colour.g;
  image_.samples[i + 2] = colour.b;
}

}  // namespace mapfix::io
