#pragma once
// mapfix-track's command line (an interface others script against: keep the names).
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/model_loader.hpp"

namespace mapfix::apps {

struct TrackOptions {
  std::vector<io::ModelFile> models;
  bool have_intrinsics = false;
  Intrinsics intrinsics;
  std::string frames;
  int first = 0;
  int last = -1;
  std::string init_pose;
  bool init_auto = false;        // --init auto: the localizer starts (and restarts) the tracker
  std::string db;                // --db: the localizer's database (mapfix-db): a file or a tile set
  io::LocateDbSource db_source;  // --db and --near N,E[,R]: the tiles around a position estimate
  UpAxis up = UpAxis::kPosZ;
  std::string ahrs;
  std::string gps;  // --gps: mapfix-sim's gps.csv format (io::loadGpsCsv)
  bool preload = false;
  std::string overlay_dir;
  std::string config;
  std::string out;
  double fps = 30.0;
  bool quiet = false;
};

// Parses argv; false with a message (usage included where it helps) on any error.
bool parseTrackOptions(int argc, char** argv, TrackOptions* options, std::string* error);
const char* trackUsage();

}  // namespace mapfix::apps
