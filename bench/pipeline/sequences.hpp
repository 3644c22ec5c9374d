#pragma once
// The sequences mapfix-bench-pipeline runs, preloaded: ViSP's Castle-simu (chateau.cao + the cube
// placed by tests/data/castle_simu/cube_placement.txt, 700,700,320,240, from the frame-1 truth),
// mbt/cube (cube.cao, cube.xml, cube.0.pos), and simulator flights written by mapfix-sim
// (frame_%04d.pgm, gt.csv, model_perturbed.obj; from the first true pose).
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/scene_data.hpp"

namespace mapfix::bench {

struct Sequence {
  std::string name;        // castle, cube, outdoor, indoor
  std::string visp_name;   // the visp_run.hpp data set of the same frames, or empty
  io::SceneData scene;
  Intrinsics intrinsics;   // with width and height of the frames
  UpAxis up = UpAxis::kPosZ;
  Pose init_pose;          // camera_T_model at the first frame
  std::vector<io::GreyImage> frames;
  std::vector<int> numbers;  // frame numbers (time stamps are number / fps)
  std::vector<std::string> paths;
  double fps = 30.0;
  // A simulated flight's DIR/tracker.cfg (mapfix-track --config keys, e.g. the survey's map.sigma_m, as
  // scripts/run.sh and scripts/bench.sh write it), or empty: the tracker's defaults.
  std::string tracker_config;
};

struct SequenceOptions {
  std::string visp_root;     // ViSP-images
  std::string source_root;   // the checkout (tests/data/castle_simu/cube_placement.txt)
  int max_frames = 0;        // 0: all
};

// "castle", "cube", or "NAME=DIR" for a mapfix-sim output directory (intrinsics and up axis from
// its camera.txt, the tracker's model from model_perturbed.obj, the start pose from gt.csv, the
// tracker settings from tracker.cfg when the directory has one).
bool loadSequence(const std::string& spec, const SequenceOptions& options, Sequence* out, std::string* error);

}  // namespace mapfix::bench
