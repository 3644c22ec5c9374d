#pragma once
// The pictures the apps' --overlay options write (mapfix-track, mapfix-locate, mapfix-sim): a frame
// in grey with lines drawn over it in colour, one pixel wide, clipped at the image's border.
#include <Eigen/Core>
#include <cstdint>

#include "mapfix/base/image_view.hpp"
#include "mapfix/io/image_file.hpp"

namespace mapfix::io {

struct Rgb {
  std::uint8_t r, g, b;
};

class OverlayCanvas {
 public:
  // dim: grey halved and lifted, so that coloured lines stand out on bright walls.
  explicit OverlayCanvas(ConstImageU8 grey, bool dim = true);
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb colour);
  void dot(const Eigen::Vector2d& p, Rgb colour);
  // A frame `width` pixels wide just inside the image's border: a status at a glance.
  void border(int width, Rgb colour);
  const Image& image() const { return image_; }

 private:
  void set(int x, int y, Rgb colour);
  Image image_;
};

}  // namespace mapfix::io
