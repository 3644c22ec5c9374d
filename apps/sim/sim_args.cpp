#include "sim_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"

namespace mapfix::sim_app {
namespace {

bool toDouble(const std::string& s, double* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end != nullptr && *end == '\0' && errno == 0 && std::isfinite(*v);
}

bool toInt(const std::string& s, long long lo, long long hi, long long* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtoll(s.c_str(), &end, 10);
  return !s.empty() && end != nullptr && *end == '\0' && errno == 0 && *v >= lo && *v <= hi;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

bool parseSize(const std::string& v, Intrinsics* k) {
  const std::vector<std::string> p = split(v, 'x');
  long long w = 0, h = 0;
  if (p.size() != 2 || !toInt(p[0], 8, 8192, &w) || !toInt(p[1], 8, 8192, &h)) return false;
  k->width = int(w);
  k->height = int(h);
  return true;
}

bool parseIntrinsics(const std::string& v, Intrinsics* k) {
  const std::vector<std::string> p = split(v, ',');
  if (p.size() != 4 && p.size() != 9) return false;
  double x[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!toDouble(p[i], &x[i])) return false;
  }
  if (!(x[0] > 0) || !(x[1] > 0)) return false;
  k->fx = x[0];
  k->fy = x[1];
  k->cx = x[2];
  k->cy = x[3];
  k->distortion.k1 = x[4];
  k->distortion.k2 = x[5];
  k->distortion.p1 = x[6];
  k->distortion.p2 = x[7];
  k->distortion.k3 = x[8];
  return true;
}

// A number option in [lo, hi].
std::function<bool(const std::string&)> number(double* out, double lo, double hi) {
  return [out, lo, hi](const std::string& v) { return toDouble(v, out) && *out >= lo && *out <= hi; };
}

}  // namespace

const char* simUsage() {
  return "usage: mapfix-sim --out DIR [--scene campus|corridor | --model FILE.obj|.cao [--place 4x4] ... --up AXIS] [--trajectory gt.csv]\n"
         "         [--frames N] [--fps F] [--size WxH] [--intrinsics fx,fy,cx,cy[,k1,k2,p1,p2,k3]] [--supersample 1-4]\n"
         "         [--seed N] [--noise SIGMA] [--blur SIGMA_PX] [--exposure GAIN] [--exposure-jitter F]\n"
         "         [--map-sigma M] [--ahrs-noise-deg D] [--ahrs-yaw-offset-deg D] [--gps-sigma M] [--format pgm|png]\n"
         "         [--overlay] [--overlay-map exact|perturbed] [--quiet]\n"
         "Writes DIR/frame_%04d.pgm, gt.csv (camera_T_model), ahrs.csv, gps.csv, model.obj, model_perturbed.obj,\n"
         "camera.txt; with --overlay also overlay_%04d.png (visible model lines in red). See docs/SIMULATOR.md.\n";
}

bool parseSimArgs(int argc, const char* const* argv, SimOptions* o, bool* help, std::string* error) {
  *help = false;
  o->intrinsics.width = 640;
  o->intrinsics.height = 480;
  long long tmp = 0;
  Intrinsics given;
  const std::map<std::string, std::function<bool(const std::string&)>> with_value = {
      {"--scene", [o](const std::string& v) { o->scene = v; return v == "campus" || v == "corridor"; }},
      {"--model", [o](const std::string& v) {
         o->model_paths.push_back(v), o->model_places.emplace_back();
         return !v.empty();
       }},
      {"--place", [o](const std::string& v) {
         if (o->model_places.empty() || !o->model_places.back().empty()) return false;  // one per --model
         return o->model_places.back() = v, !v.empty();
       }},
      {"--up", [o](const std::string& v) { o->up = v; return parseUpAxis(v.c_str()).ok(); }},
      {"--trajectory", [o](const std::string& v) { o->trajectory_csv = v; return !v.empty(); }},
      {"--frames", [o, &tmp](const std::string& v) { return toInt(v, 1, 1000000, &tmp) && (o->frames = int(tmp), true); }},
      {"--fps", number(&o->fps, 0.1, 1000)},
      {"--size", [o](const std::string& v) { return parseSize(v, &o->intrinsics); }},
      {"--intrinsics", [o, &given](const std::string& v) { return (o->intrinsics_given = parseIntrinsics(v, &given)); }},
      {"--supersample", [o, &tmp](const std::string& v) { return toInt(v, 1, 4, &tmp) && (o->supersample = int(tmp), true); }},
      {"--seed", [o, &tmp](const std::string& v) { return toInt(v, 0, (1ll << 62), &tmp) && (o->seed = std::uint64_t(tmp), true); }},
      {"--noise", number(&o->noise_sigma, 0, 64)},
      {"--blur", number(&o->blur_sigma_px, 0, 8)},
      {"--exposure", number(&o->exposure, 0.01, 100)},
      {"--exposure-jitter", number(&o->exposure_jitter, 0, 0.9)},
      {"--map-sigma", number(&o->map_sigma_m, 0, 100)},
      {"--ahrs-noise-deg", number(&o->ahrs_noise_deg, 0, 90)},
      {"--ahrs-yaw-offset-deg", number(&o->ahrs_yaw_offset_deg, -180, 180)},
      {"--gps-sigma", number(&o->gps_sigma_m, 0, 10000)},
      {"--out", [o](const std::string& v) { o->out_dir = v; return !v.empty(); }},
      {"--format", [o](const std::string& v) { o->format = v; return v == "pgm" || v == "png"; }},
      {"--overlay-map", [o](const std::string& v) {
         o->overlay_perturbed = v == "perturbed";
         return v == "exact" || v == "perturbed";
       }},
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      *help = true;
      return true;
    }
    if (arg == "--quiet" || arg == "--overlay") {
      (arg == "--quiet" ? o->quiet : o->overlay) = true;
      continue;
    }
    const auto it = with_value.find(arg);
    if (it == with_value.end()) {
      *error = "unknown option '" + arg + "'";
      return false;
    }
    if (i + 1 >= argc) {
      *error = arg + " needs a value";
      return false;
    }
    const std::string value = argv[++i];
    if (!it->second(value)) {
      *error = "bad value for " + arg + ": '" + value + "'";
      return false;
    }
  }
  if (!o->model_paths.empty() && o->trajectory_csv.empty()) {
    *error = "--model needs --trajectory (the built-in flights belong to the built-in scenes)";
    return false;
  }
  if (o->out_dir.empty()) {
    *error = "--out DIR is required";
    return false;
  }
  if (o->intrinsics_given) {
    given.width = o->intrinsics.width;
    given.height = o->intrinsics.height;
    o->intrinsics = given;
  } else {
    // Default lens: about 56 x 43 degrees, principal point at the image centre.
    o->intrinsics.fx = o->intrinsics.fy = 0.9375 * o->intrinsics.width;
    o->intrinsics.cx = (o->intrinsics.width - 1) / 2.0;
    o->intrinsics.cy = (o->intrinsics.height - 1) / 2.0;
  }
  return true;
}

}  // namespace mapfix::sim_app
