#include "visp_run.hpp"

#include <visp3/core/vpPoseVector.h>

#include <chrono>
#include <cstdio>
#include <fstream>

namespace mapfix::bench {
namespace {

VispDataset castle(const std::string& root) {
  const std::string d = root + "/mbt-depth/Castle-simu/";
  VispDataset s;
  s.name = "castle";
  s.config = d + "Config/chateau.xml";
  s.init_pose = d + "CameraPose/Camera_001.txt";
  s.models = {d + "Models/chateau.cao", d + "Models/cube.cao"};
  vpHomogeneousMatrix cube_placement;  // as ViSP's own regression test places the cube
  cube_placement[0][0] = -1;
  cube_placement[0][3] = -0.2;
  cube_placement[1][1] = 0;
  cube_placement[1][2] = 1;
  cube_placement[1][3] = 0.12;
  cube_placement[2][1] = 1;
  cube_placement[2][2] = 0;
  cube_placement[2][3] = -0.15;
  s.placements = {vpHomogeneousMatrix(), cube_placement};
  s.image_pattern = d + "Images/Image_%04d.pgm";
  s.first = 1;
  s.last = 40;
  return s;
}

VispDataset cube(const std::string& root) {
  const std::string d = root + "/mbt/";
  VispDataset s;
  s.name = "cube";
  s.config = d + "cube.xml";
  s.init_pose = d + "cube.0.pos";
  s.pose_is_pos = true;
  s.models = {d + "cube.cao"};
  s.placements = {vpHomogeneousMatrix()};
  s.image_pattern = d + "cube/image%04d.pgm";
  s.first = 0;
  s.last = 217;
  return s;
}

}  // namespace

bool vispDataset(const std::string& name, const std::string& root, VispDataset* out) {
  if (name == "castle") *out = castle(root);
  else if (name == "cube") *out = cube(root);
  else return false;
  return true;
}

std::string vispFramePath(const VispDataset& d, int frame) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, d.image_pattern.c_str(), frame);
  return buf;
}

bool readVispInitPose(const VispDataset& d, vpHomogeneousMatrix* camera_T_model) {
  std::ifstream in(d.init_pose);
  if (!in) return false;
  if (d.pose_is_pos) {
    vpPoseVector p;
    for (unsigned i = 0; i < 6; ++i) in >> p[i];
    *camera_T_model = vpHomogeneousMatrix(p);
  } else {
    for (unsigned r = 0; r < 4; ++r)
      for (unsigned c = 0; c < 4; ++c) in >> (*camera_T_model)[r][c];
  }
  return bool(in);
}

bool VispTracker::load(const VispDataset& d, const std::string& mode, std::string* error) {
  if (mode != "edge" && mode != "edge+klt") {
    *error = "unknown ViSP mode " + mode;
    return false;
  }
  const int type = mode == "edge" ? vpMbGenericTracker::EDGE_TRACKER
                                  : vpMbGenericTracker::EDGE_TRACKER | vpMbGenericTracker::KLT_TRACKER;
  tracker_ = std::make_unique<vpMbGenericTracker>(1, type);
  try {
    tracker_->loadConfigFile(d.config, false);
    for (std::size_t i = 0; i < d.models.size(); ++i) tracker_->loadModel(d.models[i], false, d.placements[i]);
  } catch (const vpException& e) {
    *error = "cannot load " + d.name + ": " + e.getMessage();
    return false;
  }
  tracker_->setDisplayFeatures(false);
  return true;
}

bool VispTracker::start(const vpImage<unsigned char>& image, const vpHomogeneousMatrix& camera_T_model) {
  try {
    tracker_->initFromPose(image, camera_T_model);
  } catch (const vpException& e) {
    std::fprintf(stderr, "ViSP initFromPose: %s\n", e.getMessage());
    return false;
  }
  return true;
}

double VispTracker::track(const vpImage<unsigned char>& image) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    tracker_->track(image);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  } catch (const vpException& e) {
    std::fprintf(stderr, "ViSP track: %s\n", e.getMessage());
    return -1.0;
  }
}

vpHomogeneousMatrix VispTracker::pose() const {
  vpHomogeneousMatrix m;
  tracker_->getPose(m);
  return m;
}

}  // namespace mapfix::bench
