#include "sim_renderer.hpp"

#include <errno.h>

#include <algorithm>
#include <cstring>

#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/sim/post_effects.hpp"

namespace mapfix::node {

// A model file as a scene: its faces are what the camera sees and what the tracker is given, in
// one lightly textured material so blur and noise have something to act on (as mapfix-sim --model).
bool simModelFiles(const SimOptions& options, std::vector<io::ModelFile>* files, std::string* error) {
  files->clear();
  for (std::size_t i = 0; i < options.model_files.size(); ++i) {
    files->push_back(io::ModelFile{options.model_files[i], Eigen::Matrix4d::Identity()});
    Pose placement;
    if (i >= options.model_places.size() || options.model_places[i].empty()) continue;
    if (!io::loadInitPose(options.model_places[i], &placement, error)) return *error = "sim.place: " + *error, false;
    files->back().model_T_file = placement.matrix();
  }
  return true;
}

bool SceneRenderer::loadModelScene(UpAxis up, std::string* error) {
  std::vector<io::ModelFile> files;
  if (!simModelFiles(options_, &files, error)) return false;
  if (!io::modelSimScene(files, up, &scene_, error)) return *error = "sim.model: " + *error, false;
  scene_.map_sigma_m = 0;  // the tracker gets the same file (model.file), exact
  return true;
}

bool SceneRenderer::loadFlight(std::string* error) {
  if (options_.trajectory_file.empty()) {
    flight_ = io::builtInFlight(options_.scene, options_.frames);
    if (flight_.empty()) return *error = "sim.frames: the built-in flight is empty", false;
    return true;
  }
  std::vector<io::TrajectoryRow> rows;
  if (!io::readTrajectoryCsv(options_.trajectory_file, &rows, error)) return false;
  // Forward, back, forward, ...: the turn-arounds are the only change of direction.
  const std::size_t n = rows.size(), period = n > 1 ? 2 * n - 2 : 1;
  for (std::size_t k = 0; k < std::size_t(std::max(options_.frames, 1)); ++k) {
    const std::size_t i = k % period;
    flight_.push_back({std::int64_t(k), rows[i < n ? i : period - i].camera_T_model});
  }
  return true;
}

bool SceneRenderer::init(const SimOptions& options, const Intrinsics& intrinsics, UpAxis model_up, std::string* error) {
  options_ = options;
  intrinsics_ = intrinsics;
  if (!options.model_files.empty()) {
    if (!loadModelScene(model_up, error)) return false;
  } else if (!io::buildSceneByName(options.scene, options.seed, &scene_)) {
    return *error = "sim.scene '" + options.scene + "' (campus or corridor)", false;
  }
  if (!loadFlight(error)) return false;
  RasterConfig config;
  config.intrinsics = intrinsics;
  config.supersample = options.supersample;
  memory_.assign(Rasterizer::arenaBytes(config), 0);
  arena_ = Arena(memory_.data(), memory_.size());
  if (!ok(raster_.init(config, arena_))) {
    *error = "the simulator cannot render this camera (intrinsics, size or supersample)";
    return false;
  }
  return true;
}

int SceneRenderer::render(std::uint64_t index, double, ImageU8 out, Pose* camera_T_model) {
  if (index >= flight_.size()) return -EPIPE;
  const Pose& pose = flight_[std::size_t(index)].camera_T_model;
  if (index >= options_.blank_first && index <= options_.blank_last) {  // a covered lens: nothing to see
    for (int y = 0; y < out.height; ++y) std::memset(out.row(y), 90, std::size_t(out.width));
    *camera_T_model = pose;
    return 0;
  }
  if (!ok(raster_.render(scene_.rendered.view(), scene_.materialView(), pose, scene_.lighting, out))) return -EINVAL;
  // The noise seed follows the frame, so a frame's pixels do not depend on which frames ran before.
  const std::uint64_t noise_seed = options_.seed * 0x9E3779B97F4A7C15ull + index;
  if (!ok(applyBlur(out, options_.blur_sigma_px)) || !ok(addGaussianNoise(out, options_.noise_sigma, noise_seed)))
    return -EINVAL;
  *camera_T_model = pose;
  return 0;
}

}  // namespace mapfix::node
