// Model files as a simulator scene (mapfix-sim --model, the node's sim.model): what the
// tracker is given is all that is rendered (no clutter), in one material with a light texture so
// blur and noise have something to act on, lit from the same sky direction as the built-in
// scenes whatever the model's up axis is.
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/sim_scene.hpp"

namespace mapfix::io {

bool modelSimScene(const std::vector<ModelFile>& files, UpAxis up, SimScene* scene, std::string* error) {
  ModelLoadOptions options;
  options.scene.up = upVector(up);
  SceneData data;
  LoadError load_error;
  if (!loadModel(files, options, &data, &load_error)) return *error = load_error.toString(), false;
  const std::string name = files.empty() ? "model" : files.front().path;
  *scene = emptySimScene(name, 0.05, Eigen::Vector3d::Zero(), 0.35, 0.65, 210);
  scene->up = up;
  // The default light is given for a z-up model (level frame north = +x, east = -y, down = -z);
  // the same direction in the level frame, expressed in this model's axes.
  const Eigen::Vector3d to_light_level = levelRModel(UpAxis::kPosZ) * Lighting().to_light_model;
  scene->lighting.to_light_model = levelRModel(up).transpose() * to_light_level;
  const std::uint16_t material = scene->addMaterial(190, TextureKind::kNoise, 0.05, 12);
  SimMesh& m = scene->tracker_model;
  m.beginGroup(name);
  for (const Eigen::Vector3d& v : data.vertices) m.addVertex(v);
  for (const Triangle& t : data.triangles) (void)m.addPolygon({t.v[0], t.v[1], t.v[2]}, material);
  if (m.triangles.empty()) return *error = name + ": no faces to render", false;
  scene->rendered = m;
  return true;
}

}  // namespace mapfix::io
