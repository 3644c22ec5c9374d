#include "sim_overlay.hpp"

#include <vector>

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/io/overlay_canvas.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/model/visible_lines.hpp"

namespace mapfix::sim_app {

struct LineOverlay::State {
  io::SceneData scene;
  std::vector<unsigned char> memory;
  Arena arena;
  VisibleLines lines;
  FixedVector<VisibleSegment, 8192> segments;
};

LineOverlay::LineOverlay() : state_(new State) {}
LineOverlay::~LineOverlay() = default;

bool LineOverlay::init(const io::SimMesh& model, UpAxis up, const Intrinsics& intrinsics,
                       std::string* error) {
  io::SceneBuilder builder;
  for (const Eigen::Vector3d& v : model.vertices) (void)builder.addVertex(v);
  io::LoadError load_error;
  for (const std::vector<std::uint32_t>& loop : model.polygons) {
    if (!builder.addPolygon(loop, "", io::SourceRef{"simulated model", 0}, &load_error)) {
      *error = load_error.toString();
      return false;
    }
  }
  io::SceneOptions options;
  options.up = upVector(up);
  state_->scene = builder.finish(options);
  VisibleLinesConfig config;
  config.up_model = options.up;
  state_->memory.assign(VisibleLines::arenaBytes(intrinsics, config), 0);
  state_->arena = Arena(state_->memory.data(), state_->memory.size());
  if (!ok(state_->lines.init(Camera(intrinsics), config, &state_->arena))) {
    *error = "visible lines: the camera cannot be used";
    return false;
  }
  return true;
}

int LineOverlay::draw(const io::GreyImage& frame, const Pose& camera_T_model, io::Image* out) {
  io::OverlayCanvas canvas(frame.view(), false);
  // A full buffer keeps what fit: the picture then shows fewer lines, which is still truthful.
  (void)state_->lines.compute(state_->scene.view(), camera_T_model, &state_->segments);
  for (const VisibleSegment& s : state_->segments) canvas.line(s.uv[0], s.uv[1], io::Rgb{255, 40, 40});
  *out = canvas.image();
  return int(state_->segments.size());
}

}  // namespace mapfix::sim_app
