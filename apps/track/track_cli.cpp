#include "track_cli.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "mapfix/io/track_inputs.hpp"

namespace mapfix::apps {
namespace {

bool parseInt(const std::string& text, int* out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || v < -1 || v > 100000000) return false;
  *out = int(v);
  return true;
}

// A 4x4 placement (model_T_file) for the preceding --model, from a text file of 16 numbers.
bool loadPlacement(const std::string& path, Eigen::Matrix4d* m, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = "--place " + path + ": cannot open";
    return false;
  }
  for (int i = 0; i < 16; ++i) {
    if (!(in >> (*m)(i / 4, i % 4))) {
      *error = "--place " + path + ": want 16 numbers (a 4x4 model_T_file)";
      return false;
    }
  }
  return true;
}

}  // namespace

const char* trackUsage() {
  return "usage: mapfix-track --model FILE [--place 4x4FILE] [--model FILE ...]\n"
         "                    --intrinsics fx,fy,cx,cy[,k1,k2,p1,p2,k3] | --camera FILE\n"
         "                    --frames PATTERN|DIR [--first N] [--last N]\n"
         "                    --init-pose FILE | --init auto --db DB [--near N,E[,R]] --ahrs FILE\n"
         "                    [--up AXIS] [--ahrs FILE] [--gps FILE] [--preload]\n"
         "                    [--overlay DIR] [--config FILE] [--fps HZ] [--quiet] --out FILE.csv\n"
         "       mapfix-track --config-keys   (every --config key with its default)\n";
}

bool parseTrackOptions(int argc, char** argv, TrackOptions* o, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--preload") { o->preload = true; continue; }
    if (k == "--quiet") { o->quiet = true; continue; }
    if (k == "--help" || k == "-h") { *error = ""; return false; }
    if (i + 1 >= argc) { *error = k + " needs a value"; return false; }
    const std::string v = argv[++i];
    if (k == "--model") o->models.push_back(io::ModelFile{v, Eigen::Matrix4d::Identity()});
    else if (k == "--place") {
      if (o->models.empty()) { *error = "--place must follow the --model it places"; return false; }
      if (!loadPlacement(v, &o->models.back().model_T_file, error)) return false;
    } else if (k == "--intrinsics") {
      if (!io::parseIntrinsics(v, &o->intrinsics, error)) return false;
      o->have_intrinsics = true;
    } else if (k == "--camera") {
      if (!io::loadCameraFile(v, &o->intrinsics, error)) return false;
      o->have_intrinsics = true;
    } else if (k == "--frames") o->frames = v;
    else if (k == "--first") { if (!parseInt(v, &o->first)) { *error = "--first wants a frame number"; return false; } }
    else if (k == "--last") { if (!parseInt(v, &o->last)) { *error = "--last wants a frame number"; return false; } }
    else if (k == "--init-pose") o->init_pose = v;
    else if (k == "--init") {
      if (v != "auto") { *error = "--init takes 'auto' (or give --init-pose FILE)"; return false; }
      o->init_auto = true;
    } else if (k == "--db") o->db = o->db_source.path = v;
    else if (k == "--near") {
      if (!io::parseLocateNear(v, &o->db_source, error)) return false;
    }
    else if (k == "--up") {
      Result<UpAxis> up = parseUpAxis(v.c_str());
      if (!up.ok()) { *error = "--up wants one of +x -x +y -y +z -z, got '" + v + "'"; return false; }
      o->up = *up;
    } else if (k == "--ahrs") o->ahrs = v;
    else if (k == "--gps") o->gps = v;
    else if (k == "--overlay") o->overlay_dir = v;
    else if (k == "--config") o->config = v;
    else if (k == "--out") o->out = v;
    else if (k == "--fps") {
      o->fps = std::strtod(v.c_str(), nullptr);
      if (!(o->fps > 0 && o->fps < 10000)) { *error = "--fps wants a rate in Hz"; return false; }
    } else { *error = "unknown option " + k; return false; }
  }
  if (o->models.empty()) *error = "--model is required";
  else if (!o->have_intrinsics) *error = "--intrinsics or --camera is required";
  else if (o->frames.empty()) *error = "--frames is required";
  else if (o->init_pose.empty() && !o->init_auto) *error = "--init-pose FILE or --init auto is required";
  else if (!o->init_pose.empty() && o->init_auto) *error = "give --init-pose or --init auto, not both";
  else if (o->init_auto && o->db.empty()) *error = "--init auto needs --db DB (made by mapfix-db)";
  else if (o->db_source.near_set && !o->init_auto)
    *error = "--near is the position estimate of --init auto";
  else if (o->init_auto && o->ahrs.empty()) *error = "--init auto needs --ahrs FILE (roll and pitch give the localizer gravity)";
  else if (o->out.empty()) *error = "--out is required";
  return error->empty();
}

}  // namespace mapfix::apps
