#pragma once
// Pictures of the tracker model's visible lines (core's VisibleLines, with the line model that
// apps/io derives from the model's polygons) drawn over a rendered frame: the check that the
// frames and the model agree, and the docs' illustration.
#include <memory>
#include <string>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/sim_scene.hpp"

namespace mapfix::sim_app {

class LineOverlay {
 public:
  LineOverlay();
  ~LineOverlay();
  // `model` is the map whose lines are drawn (the scene's tracker model, or its perturbed copy);
  // false with a message when it has no usable polygons or the camera is invalid.
  bool init(const io::SimMesh& model, UpAxis up, const Intrinsics& intrinsics, std::string* error);
  // The frame in grey with the visible model lines in red; returns the number of segments drawn.
  int draw(const io::GreyImage& frame, const Pose& camera_T_model, io::Image* out);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace mapfix::sim_app
