#include "tracker_source.hpp"

#include <errno.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace mapfix::node {

namespace {
// GPS_RAW_INT's position (degE7, mm) as geodetic coordinates.
Geodetic geodeticFromAutopilot(const AutopilotState& a) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Geodetic g;
  g.lat_rad = a.lat_e7 * 1e-7 * kDeg;
  g.lon_rad = a.lon_e7 * 1e-7 * kDeg;
  g.height_m = a.alt_mm * 1e-3;
  return g;
}
}  // namespace

bool sceneDataFromSimMesh(const io::SimMesh& mesh, UpAxis up, const std::string& name, io::SceneData* out,
                          std::string* error) {
  io::SceneBuilder builder;
  for (const Eigen::Vector3d& v : mesh.vertices) (void)builder.addVertex(v);
  io::LoadError load_error;
  for (const std::vector<std::uint32_t>& loop : mesh.polygons) {
    if (!builder.addPolygon(loop, "", io::SourceRef{name, 0}, &load_error)) {
      *error = load_error.toString();
      return false;
    }
  }
  io::SceneOptions options;
  options.up = upVector(up);
  *out = builder.finish(options);
  return true;
}

bool TrackerPoseSource::init(io::SceneData scene, const Intrinsics& intrinsics, UpAxis up, const OutputFrames& frames,
                             const TrackerConfig& tracker_config, std::string* error) {
  scene_ = std::move(scene);
  if (scene_.edges.empty()) return *error = "the model has no edges to track", false;
  intrinsics_ = intrinsics;
  up_ = up;
  frames_ = frames;
  config_ = tracker_config;
  config_.visible.up_model = upVector(up);
  config_.ekf.level_R_model = levelRModel(up);
  memory_.assign(Tracker::arenaBytes(config_, intrinsics), 0);
  arena_ = Arena(memory_.data(), memory_.size());
  tracker_ = std::make_unique<Tracker>();
  if (const Status s = tracker_->init(config_, Camera(intrinsics), scene_.view(), arena_); !ok(s))
    return *error = std::string("tracker init: ") + statusString(s), false;
  return true;
}

bool TrackerPoseSource::attitude(const AutopilotState& a, std::int64_t t_ns, Eigen::Matrix3d* level_R_camera) const {
  if (!a.has_attitude || double(t_ns - a.t_attitude_ns) > max_attitude_age_ms * 1e6) return false;
  *level_R_camera = levelRCameraFromAutopilot(a, frames_);
  return true;
}

bool TrackerPoseSource::startPending(std::int64_t t_us) {
  if (!pending_start_) return true;
  // As mapfix-track starts from its initial pose: start.* keys (0.6 degrees, 1 % of the distance) and map.sigma_m.
  if (!ok(tracker_->start(t_us - 1, start_pose_, startCovariance(config_, start_pose_))))
    return state_ = "tracker: initial pose refused", false;
  relocalized_ = started_once_;
  started_once_ = true;
  pending_start_ = false;
  ++stats_.starts;
  return true;
}

// Roll and pitch for the localizer: the autopilot's attitude when fresh, else the simulator's AHRS
// (stepped once per frame, so its slow bias wanders at the frame rate).
bool TrackerPoseSource::gravity(const FrameSlot& frame, const AutopilotState& autopilot, RollPitchYaw* ahrs) {
  Eigen::Matrix3d level_R_camera;
  if (attitude(autopilot, frame.t_capture_ns, &level_R_camera))
    return *ahrs = ahrsFromCameraRLevel(level_R_camera.transpose()), true;
  if (!sim_ahrs_ || !frame.has_truth) return false;
  return *ahrs = sim_rpy_, true;
}

void TrackerPoseSource::setAutoStartAtGps(const io::LocateDbSource& db, const Intrinsics& intrinsics,
                                          const io::AutoStartOptions& options, std::unique_ptr<io::SimAhrs> sim_ahrs) {
  gps_start_ = std::make_unique<GpsStart>(GpsStart{db, intrinsics, options, 0, 0});
  sim_ahrs_ = std::move(sim_ahrs);
  state_ = kWaitingGps;
}

// The first new 3D fix (in the model's level frame through model.origin) is the position estimate
// the tiles are loaded around, on the loader thread (firstTilesDone() brings them in); always
// false: nothing to locate with on this frame.
bool TrackerPoseSource::startAtGps(const AutopilotState& a, std::int64_t t_ns) {
  if (starting_ || !gps_origin_ || !a.has_gps || a.t_gps_ns == gps_start_->tried_gps_ns ||
      t_ns < gps_start_->retry_after_ns)
    return false;
  gps_start_->tried_gps_ns = a.t_gps_ns;
  const Eigen::Vector3d ned = gps_origin_->nedFromGeodetic(geodeticFromAutopilot(a));
  io::LocateDbSource db = gps_start_->db;
  db.near_set = true;
  db.north_m = gps_start_->north_m = ned.x(), db.east_m = gps_start_->east_m = ned.y();
  std::string error;
  // Off the map: checked from the set's index (or the file names and one header), so a retry does
  // not read the tiles; a bad index is said as a refusal, not as the edge of the map.
  bool refused = false;
  if (!io::hasLocateTileAround(db, &error, &refused)) {
    retryAtGps(error, t_ns);
    notice_ = refused ? "mapfix: tiles at the GPS fix refused, retrying" : "mapfix: no tiles at the GPS fix, retrying";
    return false;
  }
  std::fprintf(stderr, "mapfix-node: the first GPS fix (north %.2f, east %.2f m) is the position estimate: loading "
               "its tiles on the loader thread\n", db.north_m, db.east_m);
  starting_ = std::make_unique<io::AutoStart>();
  starting_->setScene(scene_.view());  // pose.locate.edge_check_ratio: the tracker's model
  tile_loader_.startWithInit(starting_.get(), db, gps_start_->intrinsics, gps_start_->options);
  notice_ = "mapfix: loading the tiles at the first GPS fix";
  state_ = kLoadingTiles;
  return false;
}

void TrackerPoseSource::retryAtGps(const std::string& error, std::int64_t t_ns) {
  std::fprintf(stderr, "mapfix-node: pose.db %s around the GPS fix (north %.2f, east %.2f m): %s; next try in 5 s\n",
               gps_start_->db.path.c_str(), gps_start_->north_m, gps_start_->east_m, error.c_str());
  gps_start_->retry_after_ns = t_ns + 5000000000;
}

// The first GPS fix's load has finished (a frame boundary): its AutoStart becomes the localizer,
// located from this frame on, and the loader thread goes on serving its reloads; or it was
// refused: said, retried on a fix 5 s later.
void TrackerPoseSource::firstTilesDone(io::TileLoader::Poll polled, std::int64_t t_ns) {
  if (polled == io::TileLoader::Poll::kFailed) {
    retryAtGps(tile_loader_.lastError(), t_ns);
    tile_loader_.stop();
    starting_.reset();
    notice_ = "mapfix: tiles at the GPS fix refused, retrying";
    state_ = kWaitingGps;
    return;
  }
  std::fprintf(stderr, "mapfix-node: tiles at the first GPS fix (north %.2f, east %.2f m): %s\n", gps_start_->north_m,
               gps_start_->east_m, starting_->tiles().summary().c_str());
  if (!starting_->exactMapNote().empty())
    std::fprintf(stderr, "mapfix-node: tiles at the first GPS fix: %s\n", starting_->exactMapNote().c_str());
  if (const io::TileReloader* r = starting_->tileReloader())
    std::fprintf(stderr, "mapfix-node: tile reloads without allocation: %s\n", r->sizing().c_str());
  else
    tile_loader_.stop();  // one file: nothing to reload
  auto_start_ = std::move(starting_);  // the object the loader thread holds: it stays
  gps_start_.reset();
  notice_ = "mapfix: tiles loaded at the first GPS fix";
  state_ = kLocating;
}

void TrackerPoseSource::useAutoStart(std::unique_ptr<io::AutoStart> auto_start) {
  tile_loader_.stop();  // before the AutoStart it loads into goes
  auto_start_ = std::move(auto_start);
  if (auto_start_ && auto_start_->tileReloader()) tile_loader_.start(auto_start_.get());
}

// A lost tracker on a tile set: the tiles around its last tracked position, read and merged on the
// loader thread while the frames go on with the loaded tiles (swapTiles() brings them in).
void TrackerPoseSource::followTiles() {
  if (!tile_loader_.running()) return;
  const Eigen::Vector3d p = levelRModel(up_) * last_tracked_.originOfInverse();
  tile_loader_.request(p.x(), p.y());
}

// At the start of a frame: a finished reload is swapped in (no allocation; the log line's numbers
// are the reloader's, measured on the loader thread), a failed one is reported.
void TrackerPoseSource::swapTiles(std::int64_t t_ns) {
  const io::TileLoader::Poll polled = tile_loader_.poll();
  if (starting_) {
    if (polled != io::TileLoader::Poll::kNothing) firstTilesDone(polled, t_ns);
    return;
  }
  const double n = tile_loader_.swappedNorthM(), e = tile_loader_.swappedEastM();
  if (polled == io::TileLoader::Poll::kSwapped) {
    const io::TileReloader& t = *auto_start_->tileReloader();
    std::fprintf(stderr, "mapfix-node: lost near %.2f, %.2f: tiles reloaded around it (%zu views, %.2f MB, %.1f ms "
                 "on the loader thread)\n", n, e, t.active().views.size(), double(t.activeBytes()) / 1e6, t.activeLoadMs());
    notice_ = "mapfix: tiles reloaded at the lost position";
  } else if (polled == io::TileLoader::Poll::kFailed) {
    std::fprintf(stderr, "mapfix-node: tile reload failed, keeping the loaded tiles: %s\n", tile_loader_.lastError());
    notice_ = "mapfix: tile reload failed, old tiles kept";
  }
}

// One localizer attempt on this frame; 1 when it (re)started the tracker, 0 not located, -errno.
int TrackerPoseSource::locate(const FrameSlot& frame, const AutopilotState& autopilot, std::int64_t t_us) {
  if (!auto_start_ && !startAtGps(autopilot, frame.t_capture_ns)) return 0;
  RollPitchYaw ahrs;
  if (!gravity(frame, autopilot, &ahrs)) return 0;
  ++stats_.locate_attempts;
  Pose pose;
  Matrix6d cov;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  const bool located = auto_start_->locate(frame.luma, ahrs, &pose, &cov, &error);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  stats_.locate_ms_max = std::max(stats_.locate_ms_max, ms);
  if (!error.empty()) return state_ = "tracker: localizer failed", -EINVAL;
  if (!located) return stats_.locate_out_of_time += auto_start_->lastOutOfTime(), 0;
  ++stats_.located;
  if (!ok(tracker_->start(t_us - 1, pose, cov))) return 0;  // a covariance the filter refuses: try the next frame
  hold_frames_ = kSettleFrames;
  relocalized_ = started_once_;
  started_once_ = true;
  ++stats_.starts;
  return 1;
}

bool gpsFixFromAutopilot(const AutopilotState& a, const LocalNed& origin, const Eigen::Matrix3d& level_R_model,
                         double uere_m, GpsFix* fix) {
  if (!a.has_gps) return false;
  constexpr std::uint16_t kUnknown = 0xFFFF;
  const auto sigma = [uere_m](std::uint32_t acc_mm, std::uint16_t dop) {
    return acc_mm > 0 ? acc_mm * 1e-3 : dop != kUnknown && dop > 0 ? dop * 0.01 * uere_m : 0.0;
  };
  const double sigma_h = sigma(a.h_acc_mm, a.eph), sigma_v = sigma(a.v_acc_mm, a.epv);
  if (!(sigma_h > 0.0 && sigma_v > 0.0)) return false;
  *fix = gpsFixFromLevel(origin.nedFromGeodetic(geodeticFromAutopilot(a)), sigma_h, sigma_v, level_R_model);
  return true;
}

bool TrackerPoseSource::gps(const AutopilotState& a, std::int64_t t_ns, GpsFix* fix) {
  if (!gps_origin_ || !a.has_gps || a.t_gps_ns == last_gps_ns_) return false;
  if (double(t_ns - a.t_gps_ns) > max_gps_age_ms * 1e6) return false;
  if (!gpsFixFromAutopilot(a, *gps_origin_, config_.ekf.level_R_model, gps_uere_m, fix)) return false;
  last_gps_ns_ = a.t_gps_ns;
  ++gps_fixes_;
  return true;
}

// With ekf.attitude_increment_window = 0 the tracker trusts each attitude increment to
// ekf.attitude_increment_std_deg; an autopilot attitude that scatters by more than twice that
// leaves right poses refused and the frames predicted (docs/TRACKER.md "Frames left predicted by a
// noisy --ahrs"). Said once, in the log and to the autopilot, so that a bring-up does not take it
// for a tracker or camera fault. A frame without attitude, or not the one after the last, breaks
// the chain of increments. An ATTITUDE stream slower than the camera gives a turning camera zero
// increments and then a jump, which is scatter too: the warning says how many frames reused a
// message, since the autopilot's stream rate is then the cause.
void TrackerPoseSource::watchAttitudeNoise(const FrameSlot& frame, const Eigen::Matrix3d* level_R_camera,
                                           std::int64_t t_attitude_ns) {
  if (warned_noisy_ahrs_) return;
  const bool chained = level_R_camera != nullptr && frame.sequence == attitude_scatter_sequence_ + 1;
  if (!chained) attitude_scatter_.breakChain();
  if (level_R_camera == nullptr) return;
  reused_attitudes_ += chained && t_attitude_ns == attitude_scatter_stamp_ns_;
  attitude_scatter_.addAttitude(*level_R_camera);
  attitude_scatter_sequence_ = frame.sequence;
  attitude_scatter_stamp_ns_ = t_attitude_ns;
  if (!ahrsTooNoisyForIncrementStd(config_.ekf, attitude_scatter_, kNoisyAhrsStreamSamples)) return;
  warned_noisy_ahrs_ = true;
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  const double scatter_deg = attitude_scatter_.stdRad() * kRadToDeg;
  const double floor_deg = config_.ekf.attitude_increment_std_rad * kRadToDeg;
  std::fprintf(stderr,
               "mapfix-node: warning: the autopilot's attitude (ATTITUDE) changes from frame to frame with a "
               "scatter of %.2f degree per axis (%d samples), %.1f times the %.2f degree "
               "ekf.attitude_increment_std_deg the tracker trusts it to: right poses are likely refused by the "
               "gate and left predicted. Put `ekf.attitude_increment_window = 30` in the pose.tracker_config "
               "file (the tracker then weighs the increments by their measured noise; docs/TRACKER.md).\n",
               scatter_deg, attitude_scatter_.samples(), scatter_deg / floor_deg, floor_deg);
  if (reused_attitudes_ > 0)
    std::fprintf(stderr,
                 "mapfix-node: %d of those frames reused the ATTITUDE of the frame before: the autopilot sends it "
                 "slower than the camera's frame rate, which a turning camera reads as noise; the window copes "
                 "with that too, or raise the autopilot's ATTITUDE rate to the frame rate (docs/BRINGUP.md).\n",
                 reused_attitudes_);
  if (notice_ == nullptr) notice_ = "mapfix: noisy AHRS, set attitude_increment_window";
}

int TrackerPoseSource::process(const FrameSlot& frame, const AutopilotState& autopilot, PoseEstimate* out) {
  const std::int64_t t_us = frame.t_frame_ns / 1000;  // the time the frame shows (replays: nominal)
  if (sim_ahrs_ && frame.has_truth && frame.sequence != sim_rpy_sequence_) {
    sim_rpy_ = sim_ahrs_->next(frame.camera_T_model_truth.rotation, up_);
    sim_rpy_sequence_ = frame.sequence;
  }
  if (!startPending(t_us)) return -EINVAL;
  if (tile_loader_.running()) swapTiles(frame.t_capture_ns);  // a frame boundary: the localizer and tracker are idle
  bool located_here = false;
  if (locating()) {
    const int r = locate(frame, autopilot, t_us);
    located_here = r == 1;
    if (r < 0) return r;
    if (r == 0) {
      state_ = started_once_ ? kRelocalizing : auto_start_ ? kLocating : starting_ ? kLoadingTiles : kWaitingGps;
      return 0;
    }
  }
  if (!tracker_->started()) return 0;
  if (frame.luma.width != intrinsics_.width || frame.luma.height != intrinsics_.height)
    return state_ = "tracker: frame size is not the intrinsics' size", -EINVAL;
  TrackInput input;
  input.image = frame.luma;
  input.t_us = t_us;
  Eigen::Matrix3d level_R_camera;
  if (attitude(autopilot, frame.t_capture_ns, &level_R_camera)) {  // both on the node's clock
    input.level_R_camera_ahrs = &level_R_camera;
    ++attitude_frames_;
  }
  watchAttitudeNoise(frame, input.level_R_camera_ahrs, autopilot.t_attitude_ns);
  GpsFix fix;
  if (gps(autopilot, frame.t_capture_ns, &fix)) input.gps = &fix;
  const bool was_lost = last_.status == TrackStatus::kLost;
  if (const Status s = tracker_->track(input, &last_); !ok(s)) return state_ = "tracker: frame refused", -EINVAL;
  if (last_.status == TrackStatus::kTracked) has_tracked_ = true, last_tracked_ = last_.camera_T_model;
  if (last_.status == TrackStatus::kLost && !was_lost && has_tracked_ && auto_start_) followTiles();
  switch (last_.status) {
    case TrackStatus::kTracked: state_ = "tracker: tracking"; break;
    case TrackStatus::kPredicted: state_ = "tracker: predicting (no accepted pose)"; break;
    case TrackStatus::kLost:
      state_ = auto_start_ ? kRelocalizing : "tracker: lost (no localizer: pose.init pose)";
      break;
    case TrackStatus::kInit: state_ = kWaiting; break;
  }
  if (hold_frames_ > 0 && !located_here) {  // the frames right after a localizer start (see the header)
    --hold_frames_;
    return 0;
  }
  if (last_.status != TrackStatus::kTracked) return 0;
  out->camera_T_model = last_.camera_T_model;
  outputCovariance(last_.covariance, last_.camera_T_model, frames_, out->covariance);
  out->quality = qualityFromCovariance(last_.covariance);
  out->relocalized = relocalized_;
  relocalized_ = false;
  return 1;
}

}  // namespace mapfix::node
