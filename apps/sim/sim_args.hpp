#pragma once
// mapfix-sim's command line.
#include <cstdint>
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"

namespace mapfix::sim_app {

struct SimOptions {
  std::string scene = "campus";
  // --model (repeatable) .obj or .cao: render these models (no clutter) instead of a scene;
  // --place FILE after a --model: its 4x4 model_T_file (as mapfix-track --place); empty: identity.
  std::vector<std::string> model_paths, model_places;
  std::string up = "+z";       // the model's up axis (--up), for AHRS and GPS frames
  std::string trajectory_csv;  // empty: the scene's built-in flight
  int frames = -1;             // -1: 60 for built-in flights, every row of a trajectory file
  double fps = 30.0;           // frame rate of the built-in flights
  Intrinsics intrinsics;       // width/height from --size
  bool intrinsics_given = false;
  int supersample = 2;
  std::uint64_t seed = 1;
  double noise_sigma = 2.0;     // grey levels
  double blur_sigma_px = 0.6;
  double exposure = 1.0;
  double exposure_jitter = 0.08;  // per-frame gain in exposure * [1 - j, 1 + j]
  double map_sigma_m = -1;        // -1: the scene's default (0.2 outdoor, 0.03 indoor)
  double ahrs_noise_deg = 1.0;
  double ahrs_yaw_offset_deg = 3.0;
  double gps_sigma_m = -1;  // -1: 1.5 m outdoor, 8 m indoor (horizontal; vertical 1.7x)
  std::string out_dir;
  std::string format = "pgm";  // frame files: pgm (default) or png
  bool quiet = false;
  bool overlay = false;  // also write overlay_%04d.png: visible model lines over the frame
  bool overlay_perturbed = false;  // --overlay-map perturbed: draw model_perturbed.obj's lines
};

// Parses argv; false with a one-line message in *error. *help is set by --help.
bool parseSimArgs(int argc, const char* const* argv, SimOptions* options, bool* help, std::string* error);
const char* simUsage();

}  // namespace mapfix::sim_app
