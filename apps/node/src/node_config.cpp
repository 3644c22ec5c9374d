#include "node_config.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "json.hpp"
#include "mapfix/geometry/level_frame.hpp"

namespace mapfix::node {

const char* usage() {
  return "usage: mapfix-node [--config FILE] [--camera sim|v4l2:/dev/videoN|libcamera:ID|files:PATTERN]\n"
         "                   [--uart DEVICE|none] [--baud N] [--frames N] [--gt-out FILE]\n"
         "                   [--pose-source tracker|none] [--init pose|auto] [--init-pose FILE] [--db FILE|TILES]\n"
         "                   [--near N,E[,R]] [--locate KEY=VALUE]... [--tracker-config FILE] [--fps HZ] [--threads 1|2]\n"
         "Without --config the built-in defaults apply (simulator camera, ODOMETRY out); see docs/HAL.md.\n";
}

namespace {
bool validate(const NodeConfig& cfg, std::string* error);

// Every key a section may have: a typo in a config file is an error, not a silent default.
bool checkKeys(const Json& section, const std::set<std::string>& known, const std::string& where,
               std::string* error) {
  for (const auto& kv : section.object) {
    if (!known.count(kv.first)) {
      *error = "unknown key '" + where + "." + kv.first + "'";
      return false;
    }
  }
  return true;
}

void number(const Json& s, const char* key, double* v) {
  if (const Json* j = s.find(key); j && j->isNumber()) *v = j->number;
}
template <typename Int>
void integer(const Json& s, const char* key, Int* v) {
  if (const Json* j = s.find(key); j && j->isNumber()) *v = static_cast<Int>(j->number);
}
void text(const Json& s, const char* key, std::string* v) {
  if (const Json* j = s.find(key); j && j->isString()) *v = j->string;
}
// A string or a list of strings.
void texts(const Json& s, const char* key, std::vector<std::string>* v) {
  const Json* j = s.find(key);
  if (j == nullptr) return;
  v->clear();
  if (j->isString() && !j->string.empty()) v->push_back(j->string);
  for (const Json& e : j->array) v->push_back(e.string);
}
void numbers(const Json& s, const char* key, double* v, std::size_t n) {
  if (const Json* j = s.find(key); j && j->isArray()) {
    for (std::size_t i = 0; i < n && i < j->array.size(); ++i) v[i] = j->array[i].number;
  }
}

bool readCamera(const Json& c, NodeConfig* cfg, std::string* error) {
  if (!checkKeys(c, {"source", "width", "height", "format", "fps", "buffers", "intrinsics", "loop", "preload", "nominal_fps"}, "camera", error))
    return false;
  text(c, "source", &cfg->camera);
  integer(c, "width", &cfg->capture.width);
  integer(c, "height", &cfg->capture.height);
  integer(c, "buffers", &cfg->capture.buffers);
  number(c, "fps", &cfg->capture.fps);
  number(c, "nominal_fps", &cfg->nominal_fps);
  if (const Json* l = c.find("loop")) cfg->capture.loop = l->boolean;
  if (const Json* p = c.find("preload")) cfg->capture.preload = p->boolean;
  std::string format;
  text(c, "format", &format);
  if (!format.empty()) {
    cfg->capture.format = hal::pixelFormatFromName(format.c_str());
    if (cfg->capture.format == hal::PixelFormat::kUnknown) return *error = "camera.format '" + format + "'", false;
  }
  if (const Json* in = c.find("intrinsics")) {
    if (!checkKeys(*in, {"fx", "fy", "cx", "cy", "distortion"}, "camera.intrinsics", error)) return false;
    number(*in, "fx", &cfg->fx), number(*in, "fy", &cfg->fy), number(*in, "cx", &cfg->cx), number(*in, "cy", &cfg->cy);
    numbers(*in, "distortion", cfg->dist, 5);
  }
  return true;
}

bool readOutput(const Json& o, NodeConfig* cfg, std::string* error) {
  if (!checkKeys(o, {"message", "frame"}, "output", error)) return false;
  std::string msg = "ODOMETRY", frame = "LOCAL_NED";
  text(o, "message", &msg);
  text(o, "frame", &frame);
  if (msg == "ODOMETRY") cfg->output = OutputMessage::kOdometry;
  else if (msg == "VISION_POSITION_ESTIMATE") cfg->output = OutputMessage::kVisionPositionEstimate;
  else return *error = "output.message '" + msg + "' (ODOMETRY or VISION_POSITION_ESTIMATE)", false;
  if (frame == "LOCAL_NED") cfg->odometry_frame = 1;
  else if (frame == "LOCAL_FRD") cfg->odometry_frame = 20;
  else return *error = "output.frame '" + frame + "' (LOCAL_NED or LOCAL_FRD)", false;
  return true;
}

bool readSim(const Json& s, SimOptions* sim, std::string* error) {
  if (!checkKeys(s, {"scene", "seed", "frames", "supersample", "noise_sigma", "blur_sigma_px", "map_sigma_m", "model", "place", "blank_frames",
                      "trajectory"}, "sim",
                 error))
    return false;
  text(s, "scene", &sim->scene), integer(s, "seed", &sim->seed), integer(s, "frames", &sim->frames);
  integer(s, "supersample", &sim->supersample), number(s, "noise_sigma", &sim->noise_sigma);
  number(s, "blur_sigma_px", &sim->blur_sigma_px), number(s, "map_sigma_m", &sim->map_sigma_m);
  texts(s, "model", &sim->model_files), texts(s, "place", &sim->model_places), text(s, "trajectory", &sim->trajectory_file);
  if (const Json* b = s.find("blank_frames"); b && b->isArray() && b->array.size() == 2) {
    sim->blank_first = std::uint64_t(b->array[0].number), sim->blank_last = std::uint64_t(b->array[1].number);
  }
  if (sim->model_places.size() > sim->model_files.size()) return *error = "sim.place: more placements than sim.model files", false;
  return true;
}

// pose.locate: every key is one of io::autoStartKeys(), a number in its range.
bool readLocate(const Json& l, NodeConfig* cfg, std::string* error) {
  if (!l.isObject()) return *error = "pose.locate must be an object", false;
  for (const auto& kv : l.object) {
    if (!kv.second.isNumber()) return *error = "pose.locate." + kv.first + " must be a number", false;
    if (!io::setAutoStartOption(kv.first, kv.second.number, &cfg->locate, error))
      return *error = "pose.locate." + *error, false;
    if (kv.first == "time_budget_ms") cfg->locate_budget_given = true;
  }
  return true;
}

// pose.near: [north, east] or [north, east, radius], metres, finite, the radius not negative.
bool readNear(const Json& n, NodeConfig* cfg, std::string* error) {
  const std::size_t size = n.isArray() ? n.array.size() : 0;
  bool good = size == 2 || size == 3;
  for (std::size_t i = 0; good && i < size; ++i) good = n.array[i].isNumber() && std::isfinite(n.array[i].number);
  if (good && size == 3) good = n.array[2].number >= 0;
  if (!good)
    return *error = "pose.near wants [north, east] or [north, east, radius] (metres, the model's level frame; "
                    "radius >= 0)", false;
  cfg->near_set = true;
  cfg->near_north_m = n.array[0].number, cfg->near_east_m = n.array[1].number;
  cfg->near_radius_m = size == 3 ? n.array[2].number : -1.0;
  return true;
}

// --near N,E[,R]: as mapfix-track's.
bool parseNear(const char* v, NodeConfig* cfg, std::string* error) {
  io::LocateDbSource near;
  if (!io::parseLocateNear(v, &near, error)) return false;
  cfg->near_set = true;
  cfg->near_north_m = near.north_m, cfg->near_east_m = near.east_m, cfg->near_radius_m = near.radius_m;
  return true;
}

bool readPoseSource(const Json& t, NodeConfig* cfg, std::string* error) {
  if (!checkKeys(t, {"source", "init", "init_pose", "db", "near", "locate", "tracker_config"}, "pose", error))
    return false;
  if (const Json* n = t.find("near"); n && !readNear(*n, cfg, error)) return false;
  text(t, "source", &cfg->pose_source), text(t, "init", &cfg->pose_init), text(t, "init_pose", &cfg->init_pose_file);
  text(t, "db", &cfg->database_file), text(t, "tracker_config", &cfg->tracker_config_file);
  if (const Json* l = t.find("locate"); l && !readLocate(*l, cfg, error)) return false;
  return true;
}

bool readSections(const Json& root, NodeConfig* cfg, std::string* error) {
  if (!checkKeys(root, {"camera", "mounting", "model", "pose", "sim", "output", "mavlink", "gpio", "threads"}, "",
                 error))
    return false;
  if (const Json* t = root.find("pose"); t && !readPoseSource(*t, cfg, error)) return false;
  if (const Json* s = root.find("sim"); s && !readSim(*s, &cfg->sim, error)) return false;
  if (const Json* c = root.find("camera"); c && !readCamera(*c, cfg, error)) return false;
  if (const Json* m = root.find("mounting")) {
    if (!checkKeys(*m, {"rpy_deg", "lever_arm_m"}, "mounting", error)) return false;
    numbers(*m, "rpy_deg", cfg->mount_rpy_deg, 3);
    numbers(*m, "lever_arm_m", cfg->lever_arm_m, 3);
  }
  if (const Json* m = root.find("model")) {
    if (!checkKeys(*m, {"file", "database", "up", "origin"}, "model", error)) return false;
    text(*m, "file", &cfg->model_file), text(*m, "database", &cfg->database_file), text(*m, "up", &cfg->model_up);
    if (const Json* g = m->find("origin")) {
      if (!checkKeys(*g, {"lat_deg", "lon_deg", "alt_m"}, "model.origin", error)) return false;
      number(*g, "lat_deg", &cfg->origin_lat_deg), number(*g, "lon_deg", &cfg->origin_lon_deg);
      number(*g, "alt_m", &cfg->origin_alt_m);
      cfg->has_origin = true;
    }
  }
  if (const Json* o = root.find("output"); o && !readOutput(*o, cfg, error)) return false;
  if (const Json* l = root.find("mavlink")) {
    if (!checkKeys(*l, {"uart", "baud", "sysid", "compid", "heartbeat_hz", "health_hz"}, "mavlink", error)) return false;
    text(*l, "uart", &cfg->uart), integer(*l, "baud", &cfg->baud), integer(*l, "sysid", &cfg->sysid);
    integer(*l, "compid", &cfg->compid), number(*l, "heartbeat_hz", &cfg->heartbeat_hz);
    number(*l, "health_hz", &cfg->health_hz);
  }
  if (const Json* g = root.find("gpio")) {
    if (!checkKeys(*g, {"chip", "trigger_line", "strobe_line", "pulse_us"}, "gpio", error)) return false;
    text(*g, "chip", &cfg->gpio_chip), integer(*g, "trigger_line", &cfg->trigger_line);
    integer(*g, "strobe_line", &cfg->strobe_line), integer(*g, "pulse_us", &cfg->pulse_us);
  }
  if (const Json* t = root.find("threads")) {
    if (!checkKeys(*t, {"capture_cpu", "process_cpu", "ring_slots", "count", "drop_when_full"}, "threads", error))
      return false;
    integer(*t, "capture_cpu", &cfg->capture_cpu), integer(*t, "process_cpu", &cfg->process_cpu);
    integer(*t, "ring_slots", &cfg->ring_slots), integer(*t, "count", &cfg->threads);
    if (const Json* d = t->find("drop_when_full")) cfg->drop_when_full = d->boolean;
  }
  return validate(*cfg, error);
}

bool validate(const NodeConfig& cfg, std::string* error) {
  if (!parseUpAxis(cfg.model_up.c_str()).ok()) return *error = "model.up '" + cfg.model_up + "' (+x -x +y -y +z -z)", false;
  if (cfg.pose_source != "tracker" && cfg.pose_source != "none")
    return *error = "pose source '" + cfg.pose_source + "' (tracker or none)", false;
  if (cfg.pose_init != "pose" && cfg.pose_init != "auto")
    return *error = "pose.init '" + cfg.pose_init + "' (pose or auto)", false;
  if (cfg.pose_init == "auto" && cfg.pose_source == "tracker" && cfg.database_file.empty())
    return *error = "pose.init auto needs the localizer's database (pose.db, --db)", false;
  if (cfg.near_set && cfg.pose_init != "auto")
    return *error = "pose.near (--near) is the position estimate of pose.init auto's tile set", false;
  if (cfg.threads != 1 && cfg.threads != 2) return *error = "threads " + std::to_string(cfg.threads) + " (1 or 2)", false;
  if (!(cfg.nominal_fps > 0)) return *error = "camera.nominal_fps must be positive", false;
  if (cfg.ring_slots < 1) return *error = "threads.ring_slots must be at least 1", false;
  return true;
}

// --locate KEY=VALUE: one pose.locate key.
bool parseLocateOption(const std::string& kv, NodeConfig* cfg, std::string* error) {
  const std::size_t eq = kv.find('=');
  char* end = nullptr;
  const double value = eq == std::string::npos ? 0.0 : std::strtod(kv.c_str() + eq + 1, &end);
  if (eq == std::string::npos || end == kv.c_str() + eq + 1 || *end != '\0')
    return *error = "--locate " + kv + ": want KEY=NUMBER", false;
  const std::string key = kv.substr(0, eq);
  if (!io::setAutoStartOption(key, value, &cfg->locate, error)) return *error = "--locate " + *error, false;
  if (key == "time_budget_ms") cfg->locate_budget_given = true;
  return true;
}

bool parseUnsigned(const char* s, std::uint64_t* v) {
  char* end = nullptr;
  const unsigned long long x = std::strtoull(s, &end, 10);  // NOLINT: strtoull's type
  if (end == s || *end != '\0' || s[0] == '-') return false;
  *v = x;
  return true;
}
}  // namespace

bool loadConfigFile(const std::string& path, NodeConfig* cfg, std::string* error) {
  std::ifstream in(path);
  if (!in) return *error = path + ": cannot read", false;
  std::stringstream ss;
  ss << in.rdbuf();
  Json root;
  std::string what;
  if (!parseJson(ss.str(), &root, &what)) return *error = path + ": " + what, false;
  if (!root.isObject()) return *error = path + ": the top level must be an object", false;
  if (!readSections(root, cfg, &what)) return *error = path + ": " + what, false;
  cfg->config_file = path;
  return true;
}

bool parseCommandLine(int argc, char** argv, NodeConfig* cfg, std::string* error, bool* help) {
  *help = false;
  for (int i = 1; i + 1 < argc; ++i) {  // the config file first, so the command line wins over it
    if (std::strcmp(argv[i], "--config") == 0 && !loadConfigFile(argv[i + 1], cfg, error)) return false;
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return *help = true, false;
    if (i + 1 >= argc) return *error = "missing value after " + a, false;
    const char* v = argv[++i];
    std::uint64_t n = 0;
    if (a == "--config") continue;
    if (a == "--camera") cfg->camera = v;
    else if (a == "--uart") cfg->uart = std::strcmp(v, "none") == 0 ? "" : v;
    else if (a == "--pose-source") cfg->pose_source = v;
    else if (a == "--init-pose") cfg->init_pose_file = v;
    else if (a == "--init") cfg->pose_init = v;
    else if (a == "--db") cfg->database_file = v;
    else if (a == "--tracker-config") cfg->tracker_config_file = v;
    else if (a == "--near") {
      if (!parseNear(v, cfg, error)) return false;
    }
    else if (a == "--locate") {
      if (!parseLocateOption(v, cfg, error)) return false;
    }
    else if (a == "--threads" && parseUnsigned(v, &n)) cfg->threads = int(n);
    else if (a == "--fps") cfg->capture.fps = std::strtod(v, nullptr);
    else if (a == "--gt-out") cfg->gt_out = v;
    else if (a == "--baud" && parseUnsigned(v, &n)) cfg->baud = static_cast<std::uint32_t>(n);
    else if (a == "--frames" && parseUnsigned(v, &n)) cfg->frames = n;
    else return *error = "bad option or value: " + a + " " + v, false;
  }
  return validate(*cfg, error);
}

}  // namespace mapfix::node
