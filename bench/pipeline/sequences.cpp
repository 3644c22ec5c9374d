#include "sequences.hpp"

#include <fstream>

#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"

namespace mapfix::bench {
namespace {

bool readMatrix4(const std::string& path, Eigen::Matrix4d* m, std::string* error) {
  std::ifstream in(path);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> (*m)(r, c);
  if (!in) *error = path + ": cannot read a 4x4 matrix";
  return bool(in);
}

bool loadFrames(const std::string& pattern, int first, const SequenceOptions& o, Sequence* s, std::string* error) {
  std::vector<io::FrameRef> refs;
  if (!io::listFrames(pattern, first, -1, &refs, error)) return false;
  if (o.max_frames > 0 && refs.size() > std::size_t(o.max_frames)) refs.resize(std::size_t(o.max_frames));
  for (const io::FrameRef& f : refs) {
    s->frames.emplace_back();
    if (!io::readGrey(f.path, &s->frames.back(), error)) return false;
    s->numbers.push_back(f.number);
    s->paths.push_back(f.path);
  }
  if (s->frames.empty()) {
    *error = pattern + ": no frames";
    return false;
  }
  s->intrinsics.width = s->frames.front().width;
  s->intrinsics.height = s->frames.front().height;
  return true;
}

bool loadScene(const std::vector<io::ModelFile>& files, Sequence* s, std::string* error) {
  io::ModelLoadOptions load;
  load.scene.up = upVector(s->up);
  io::LoadError le;
  if (!io::loadModel(files, load, &s->scene, &le)) {
    *error = le.toString();
    return false;
  }
  return true;
}

bool castle(const SequenceOptions& o, Sequence* s, std::string* error) {
  const std::string d = o.visp_root + "/mbt-depth/Castle-simu/";
  s->visp_name = "castle";
  s->up = UpAxis::kPosY;
  io::ModelFile cube{d + "Models/cube.cao"};
  if (!readMatrix4(o.source_root + "/tests/data/castle_simu/cube_placement.txt", &cube.model_T_file, error)) return false;
  if (!loadScene({{d + "Models/chateau.cao"}, cube}, s, error)) return false;
  if (!io::parseIntrinsics("700,700,320,240", &s->intrinsics, error)) return false;
  if (!io::loadInitPose(d + "CameraPose/Camera_001.txt", &s->init_pose, error)) return false;
  return loadFrames(d + "Images/Image_%04d.pgm", 1, o, s, error);
}

bool cube(const SequenceOptions& o, Sequence* s, std::string* error) {
  const std::string d = o.visp_root + "/mbt/";
  s->visp_name = "cube";
  s->up = UpAxis::kPosZ;
  if (!loadScene({{d + "cube.cao"}}, s, error)) return false;
  if (!io::loadCameraFile(d + "cube.xml", &s->intrinsics, error)) return false;
  if (!io::loadInitPose(d + "cube.0.pos", &s->init_pose, error)) return false;
  return loadFrames(d + "cube/image%04d.pgm", 0, o, s, error);
}

// mapfix-sim's camera.txt: "key value" lines; the intrinsics and the up axis are what the tracker needs.
bool readSimCamera(const std::string& dir, Sequence* s, std::string* error) {
  std::ifstream in(dir + "/camera.txt");
  std::string key, value, intrinsics, up = "+z";
  while (in >> key && std::getline(in >> std::ws, value)) {
    if (key == "intrinsics") intrinsics = value;
    if (key == "up") up = value;
  }
  if (intrinsics.empty()) {
    *error = dir + "/camera.txt: no intrinsics line";
    return false;
  }
  const Result<UpAxis> axis = parseUpAxis(up.c_str());
  if (!axis.ok()) {
    *error = dir + "/camera.txt: bad up axis " + up;
    return false;
  }
  s->up = *axis;
  return io::parseIntrinsics(intrinsics, &s->intrinsics, error);
}

bool simFlight(const std::string& dir, const SequenceOptions& o, Sequence* s, std::string* error) {
  if (!readSimCamera(dir, s, error)) return false;
  std::vector<io::TrajectoryRow> truth;
  if (!io::readTrajectoryCsv(dir + "/gt.csv", &truth, error)) return false;
  if (truth.empty()) {
    *error = dir + "/gt.csv: no poses";
    return false;
  }
  s->init_pose = truth.front().camera_T_model;
  if (std::ifstream(dir + "/tracker.cfg")) s->tracker_config = dir + "/tracker.cfg";
  if (!loadScene({{dir + "/model_perturbed.obj"}}, s, error)) return false;
  return loadFrames(dir + "/frame_%04d.pgm", int(truth.front().frame), o, s, error);
}

}  // namespace

bool loadSequence(const std::string& spec, const SequenceOptions& options, Sequence* out, std::string* error) {
  *out = Sequence();
  const std::size_t eq = spec.find('=');
  out->name = spec.substr(0, eq);
  bool loaded = false;
  if (eq != std::string::npos) loaded = simFlight(spec.substr(eq + 1), options, out, error);
  else if (spec == "castle") loaded = castle(options, out, error);
  else if (spec == "cube") loaded = cube(options, out, error);
  else *error = "unknown sequence " + spec + " (castle, cube or NAME=DIR of mapfix-sim output)";
  if (!loaded) *error = out->name + ": " + *error;
  return loaded;
}

}  // namespace mapfix::bench
