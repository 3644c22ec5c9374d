#pragma once
// The simulator camera's scene: a built-in scene and flight (apps/io/sim_scene.hpp,
// trajectory.hpp), or a model file along a gt.csv trajectory (as mapfix-sim --model
// --trajectory; played forward and back until sim.frames, so the motion never jumps), drawn by
// core's rasterizer at the flight's poses, with blur and noise. Everything is sized in init();
// render() allocates nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/hal/sim_camera.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/sim/rasterizer.hpp"

namespace mapfix::node {

struct SimOptions {
  std::string scene = "corridor";  // campus | corridor
  std::uint64_t seed = 1;          // clutter placement, noise, map perturbation
  int frames = 300;                // flight length (the flight ends the run: -EPIPE)
  int supersample = 2;             // anti-aliasing, 1..4
  double noise_sigma = 2.0;        // grey levels
  double blur_sigma_px = 0.5;
  double map_sigma_m = -1;  // tracker model error (block sigma; vertex sigma half); < 0: the scene's default
  // sim.model: .cao / .obj files instead of the built-in scene (up axis: model.up), a string or a
  // list; sim.place: their placements (4x4 model_T_file files, as mapfix-track --place), "" = none.
  std::vector<std::string> model_files, model_places;
  std::string trajectory_file;  // gt.csv (mapfix-sim's format) instead of the built-in flight
  // sim.blank_frames [first, last]: those frames come out uniform grey (a covered lens, a dark
  // tunnel), so the tracker loses its pose: recovery tests. Default: none.
  std::uint64_t blank_first = ~std::uint64_t(0), blank_last = 0;
};

// sim.model with sim.place as the model loader's files; false with *error for a bad placement.
bool simModelFiles(const SimOptions& options, std::vector<io::ModelFile>* files, std::string* error);

class SceneRenderer final : public hal::FrameRenderer {
 public:
  // false with *error for an unknown scene, an empty flight or intrinsics the rasterizer refuses.
  bool init(const SimOptions& options, const Intrinsics& intrinsics, UpAxis model_up, std::string* error);
  int width() const override { return intrinsics_.width; }
  int height() const override { return intrinsics_.height; }
  std::uint64_t frameCount() const override { return flight_.size(); }
  int render(std::uint64_t index, double t_s, ImageU8 out, Pose* camera_T_model) override;

  const io::SimScene& scene() const { return scene_; }
  const std::vector<io::TrajectoryRow>& flight() const { return flight_; }
  const SimOptions& options() const { return options_; }

 private:
  SimOptions options_;
  Intrinsics intrinsics_;
  bool loadModelScene(UpAxis up, std::string* error);
  bool loadFlight(std::string* error);

  io::SimScene scene_;
  std::vector<io::TrajectoryRow> flight_;
  std::vector<unsigned char> memory_;
  Arena arena_;
  Rasterizer raster_;
};

}  // namespace mapfix::node
