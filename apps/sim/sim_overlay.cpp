#include "sim_overlay.hpp"

#include <cmath>
#include <vector>

#include "mapfix/base/fixed_vector.hpp"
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

namespace {

void plot(io::Image* im, int x, int y) {
  if (x < 0 || y < 0 || x >= im->width || y >= im->height) return;
  const std::size_t i = (std::size_t(y) * std::size_t(im->width) + std::size_t(x)) * 3;
  im->samples[i] = 255;
  im->samples[i + 1] = 40;
  im->samples[i + 2] = 40;
}

void drawLine(io::Image* im, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int steps = int(std::ceil((b - a).cwiseAbs().maxCoeff())) + 1;
  for (int s = 0; s <= steps; ++s) {
    const Eigen::Vector2d p = a + (b - a) * (double(s) / steps);
    plot(im, int(std::lround(p.x())), int(std::lround(p.y())));
  }
}

}  // namespace

int LineOverlay::draw(const io::GreyImage& frame, const Pose& camera_T_model, io::Image* out) {
  out->width = frame.width;
  out->height = frame.height;
  out->channels = 3;
  out->maxval = 255;
  out->samples.assign(frame.pixels.size() * 3, 0);
  for (std::size_t i = 0; i < frame.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) out->samples[i * 3 + std::size_t(c)] = frame.pixels[i];
  }
  // A full buffer keeps what fit: the picture then shows fewer lines, which is still truthful.
  (void)state_->lines.compute(state_->scene.view(), camera_T_model, &state_->segments);
  for (const VisibleSegment& s : state_->segments) drawLine(out, s.uv[0], s.uv[1]);
  return int(state_->segments.size());
}

}  // namespace mapfix::sim_app
