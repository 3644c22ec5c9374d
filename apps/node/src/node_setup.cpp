#include "node_setup.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include "mapfix/hal/sim_camera.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/tracker_config_file.hpp"
#include "tracker_source.hpp"

namespace mapfix::node {

Intrinsics configuredIntrinsics(const NodeConfig& cfg) {
  Intrinsics k;
  k.fx = cfg.fx, k.fy = cfg.fy, k.cx = cfg.cx, k.cy = cfg.cy;
  k.distortion.k1 = cfg.dist[0], k.distortion.k2 = cfg.dist[1], k.distortion.p1 = cfg.dist[2];
  k.distortion.p2 = cfg.dist[3], k.distortion.k3 = cfg.dist[4];
  k.width = cfg.capture.width, k.height = cfg.capture.height;
  return k;
}

namespace {
// A built-in scene states its own up axis; a model file's is model.up.
UpAxis modelUp(const NodeConfig& cfg, const NodeParts& parts) {
  if (parts.renderer && cfg.model_file.empty() && cfg.sim.model_files.empty()) return parts.renderer->scene().up;
  return parseUpAxis(cfg.model_up.c_str()).value();
}

// The tracker's model: model.file when given; else, with the simulator, sim.model (the rendered
// file, exact) or the built-in scene's tracker model as surveyed (perturbed by sim.map_sigma_m,
// the scene's default when negative).
bool trackerModel(const NodeConfig& cfg, const NodeParts& parts, UpAxis up, io::SceneData* scene, std::string* error) {
  std::vector<io::ModelFile> files;
  if (!cfg.model_file.empty()) {
    files.push_back(io::ModelFile{cfg.model_file, Eigen::Matrix4d::Identity()});
  } else if (cfg.camera == "sim" && !simModelFiles(cfg.sim, &files, error)) {
    return false;
  }
  if (!files.empty()) {
    io::ModelLoadOptions options;
    options.scene.up = upVector(up);
    io::LoadError le;
    if (!io::loadModel(files, options, scene, &le)) return *error = "model: " + le.toString(), false;
    return true;
  }
  if (!parts.renderer) return *error = "the tracker needs model.file (or use --pose-source none)", false;
  const io::SimScene& s = parts.renderer->scene();
  const double sigma = cfg.sim.map_sigma_m >= 0 ? cfg.sim.map_sigma_m : s.map_sigma_m;
  const io::SimMesh mesh = sigma > 0 ? io::perturbMesh(s.tracker_model, sigma, sigma / 2, cfg.sim.seed ^ 0x3A9ull)
                                     : s.tracker_model;
  return sceneDataFromSimMesh(mesh, s.up, "built-in " + s.name, scene, error);
}

bool initialPose(const NodeConfig& cfg, const NodeParts& parts, Pose* pose, std::string* error) {
  if (!cfg.init_pose_file.empty()) return io::loadInitPose(cfg.init_pose_file, pose, error);
  // With the simulator and no localizer: the flight's first pose.
  if (parts.renderer) return *pose = parts.renderer->flight().front().camera_T_model, true;
  return *error = "the tracker needs pose.init_pose, or pose.init auto with pose.db", false;
}

// pose.db and pose.near as the localizer's source.
io::LocateDbSource databaseSource(const NodeConfig& cfg) {
  io::LocateDbSource db;
  db.path = cfg.database_file;
  db.near_set = cfg.near_set;
  db.north_m = cfg.near_north_m, db.east_m = cfg.near_east_m, db.radius_m = cfg.near_radius_m;
  return db;
}

// pose.init auto: the localizer on pose.db, with the simulator's AHRS when the camera is the
// simulator (mapfix-sim's AHRS error: 1 degree of slow bias, a 3-degree yaw offset). A tile set
// is loaded around pose.near; without it, with model.origin, around the first GPS fix (later);
// with neither, whole.
bool startByLocalizer(const NodeConfig& cfg, const NodeParts& parts, const TrackerConfig& tracker_config,
                      TrackerPoseSource* source, std::string* error) {
  io::AutoStartOptions options = localizerOptions(cfg);
  // The map's declared accuracy decides the exact-map checks unless pose.locate does (auto_start.hpp).
  if (options.given.count(io::kExactMapKey) == 0) options.exact_map = !(tracker_config.map_sigma_m > 0);
  std::unique_ptr<io::SimAhrs> ahrs;
  if (parts.renderer) ahrs = std::make_unique<io::SimAhrs>(cfg.sim.seed ^ 0xA4A5ull, cfg.nominal_fps, 1.0, 3.0);
  const io::LocateDbSource db = databaseSource(cfg);
  std::error_code ec;
  const bool tiles = !std::filesystem::is_regular_file(db.path, ec);
  if (tiles && !db.near_set && cfg.has_origin) {
    std::map<std::pair<std::int32_t, std::int32_t>, std::string> files;  // a wrong path fails now, not in flight
    if (!io::findLocateTiles(db.path, &files, error)) return *error = "pose.db " + *error, false;
    std::fprintf(stderr, "mapfix-node: pose.db %s: a tile set without pose.near: its tiles are loaded around the "
                 "first 3D GPS fix, not now\n", db.path.c_str());
    source->setAutoStartAtGps(db, configuredIntrinsics(cfg), options, std::move(ahrs));
    return true;
  }
  auto auto_start = std::make_unique<io::AutoStart>();
  auto_start->setScene(source->scene().view());  // pose.locate.edge_check_ratio: the tracker's model
  if (!auto_start->init(db, configuredIntrinsics(cfg), options, error))
    return *error = "pose.db " + cfg.database_file + ": " + *error, false;
  if (!auto_start->exactMapNote().empty())
    std::fprintf(stderr, "mapfix-node: pose.db %s: %s\n", db.path.c_str(),
                 auto_start->exactMapNote().c_str());
  if (auto_start->tiles().tiled)
    std::fprintf(stderr, "mapfix-node: pose.db %s%s: %s\n", db.path.c_str(),
                 db.near_set ? " around pose.near" : " (no pose.near, no model.origin: every tile)",
                 auto_start->tiles().summary().c_str());
  if (const io::TileReloader* r = auto_start->tileReloader())
    std::fprintf(stderr, "mapfix-node: tile reloads without allocation: %s\n", r->sizing().c_str());
  source->setAutoStart(std::move(auto_start), std::move(ahrs));
  return true;
}

bool makeTracker(const NodeConfig& cfg, NodeParts* parts, std::string* error) {
  const UpAxis up = modelUp(cfg, *parts);
  io::SceneData scene;
  if (!trackerModel(cfg, *parts, up, &scene, error)) return false;
  TrackerConfig tracker_config;
  if (!cfg.tracker_config_file.empty() && !io::loadTrackerConfig(cfg.tracker_config_file, &tracker_config, error))
    return *error = "pose.tracker_config " + *error, false;
  auto source = std::make_unique<TrackerPoseSource>();
  if (!source->init(std::move(scene), configuredIntrinsics(cfg), up, parts->frames, tracker_config, error)) return false;
  if (cfg.has_origin) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    source->setGpsOrigin(Geodetic{cfg.origin_lat_deg * kDeg, cfg.origin_lon_deg * kDeg, cfg.origin_alt_m});
  }
  if (cfg.pose_init == "auto") {
    if (!startByLocalizer(cfg, *parts, tracker_config, source.get(), error)) return false;
  } else {
    Pose start;
    if (!initialPose(cfg, *parts, &start, error)) return false;
    source->restart(start);
  }
  parts->poses = std::move(source);
  return true;
}
}  // namespace

io::AutoStartOptions localizerOptions(const NodeConfig& cfg) {
  io::AutoStartOptions options = cfg.locate;
  // A paced camera: half a frame period for the search, the rest for its line features and the
  // located frame's tracking, so an attempt does not hold the pipeline past the next frame.
  if (!cfg.locate_budget_given && cfg.capture.fps > 0)
    options.locate.localizer.time_budget_ms = 500.0 / cfg.capture.fps;
  return options;
}

bool makeNodeParts(const NodeConfig& cfg, NodeParts* parts, std::string* error) {
  if (cfg.camera == "sim") {
    parts->renderer = std::make_unique<SceneRenderer>();
    if (!parts->renderer->init(cfg.sim, configuredIntrinsics(cfg), parseUpAxis(cfg.model_up.c_str()).value(), error))
      return false;
    parts->camera = std::make_unique<hal::SimCameraSource>(parts->renderer.get());
  } else if (const int r = hal::makeCameraSource(cfg.camera, &parts->camera); r < 0) {
    return *error = "--camera " + cfg.camera + ": " + std::strerror(-r), false;
  } else if (!cfg.gt_out.empty()) {
    return *error = "--gt-out needs the simulator camera (--camera sim): only it knows the truth", false;
  }
  parts->frames = makeOutputFrames(cfg.mount_rpy_deg, cfg.lever_arm_m, modelUp(cfg, *parts));
  if (cfg.pose_source == "none") return parts->poses = std::make_unique<NoPoseSource>(), true;
  return makeTracker(cfg, parts, error);
}

}  // namespace mapfix::node
