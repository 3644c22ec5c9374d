#pragma once
// The tracker as the node's pose source: core/track's Tracker on every frame, started from an
// initial pose (pose.init pose: the configuration's pose.init_pose, or for the simulator the
// flight's first pose) or by the localizer (pose.init auto: io::AutoStart finds the first pose
// and a new one whenever the tracker is lost), with the autopilot's attitude in its prediction.
// Only accepted (`tracked`) poses go out: a prediction is not a measurement, and the autopilot's
// own filter predicts better than we can; until a pose is located nothing goes out. With a
// geodetic origin of the model (model.origin) the autopilot's GPS fixes are fused too.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mapfix/fuse/increment_scatter.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/geodetic.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/tile_loader.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/track/tracker.hpp"
#include "pose_output.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

// The tracker model of a built-in scene as the tracker's SceneData (polygons -> faces -> line
// model), optionally perturbed like a surveyed map. False with *error on a degenerate polygon.
bool sceneDataFromSimMesh(const io::SimMesh& mesh, UpAxis up, const std::string& name, io::SceneData* out,
                          std::string* error);

// A GPS_RAW_INT fix as the tracker's GpsFix: geodetic -> the model's local-level (NED) frame at
// `origin` (the model origin's geodetic position) -> model axes (level_R_model). Its sigmas: the
// receiver's h_acc / v_acc when sent, else HDOP / VDOP (eph / epv) times uere_m. False without a
// 3D fix or without a sigma.
bool gpsFixFromAutopilot(const AutopilotState& a, const LocalNed& origin, const Eigen::Matrix3d& level_R_model,
                         double uere_m, GpsFix* fix);

class TrackerPoseSource final : public PoseSource {
 public:
  // Takes the model and the tracker's settings (mapfix-track's --config keys; the up axis is set
  // here); sizes the tracker's arena. False with *error.
  bool init(io::SceneData scene, const Intrinsics& intrinsics, UpAxis up, const OutputFrames& frames,
            const TrackerConfig& config, std::string* error);
  // The settings the tracker runs with (pose.tracker_config applied, the model's up axis set).
  const TrackerConfig& trackerConfig() const { return config_; }
  // The tracker's model: also the localizer's for pose.locate.edge_check_ratio (io::AutoStart::setScene).
  const io::SceneData& scene() const { return scene_; }
  // (Re)starts from a pose at the next frame; every start after the first is a re-localization
  // (the ODOMETRY reset_counter increments on the first pose after it).
  void restart(const Pose& camera_T_model) {
    start_pose_ = camera_T_model;
    pending_start_ = true;
  }
  // pose.init auto: the localizer starts the tracker and restarts it after `lost`, one attempt
  // per frame on the processing thread (a slow attempt makes the capture thread drop frames,
  // counted by the node). Gravity comes from the autopilot's attitude, else from sim_ahrs (the
  // simulator camera's AHRS on the frame's true pose); a frame with neither is not located.
  // A tile set loaded around an estimate starts the tile loader thread (see followTiles()).
  void setAutoStart(std::unique_ptr<io::AutoStart> auto_start, std::unique_ptr<io::SimAhrs> sim_ahrs) {
    useAutoStart(std::move(auto_start));
    sim_ahrs_ = std::move(sim_ahrs);
    state_ = kLocating;
  }
  // pose.db a tile set without pose.near, with model.origin: the localizer is set up on the first
  // 3D GPS fix (GPS_RAW_INT), on the tiles around it; until then frames are not located. The
  // tiles are read on the loader thread (io::TileLoader::startWithInit) while the frames, MAVLink
  // and the heartbeat go on; the localizer starts on the first frame after they are swapped in
  // (a takeNotice() and a log line say when the load starts and when it is done). A fix with no
  // tile around it, or whose tiles are refused, is retried on a fix 5 s later.
  void setAutoStartAtGps(const io::LocateDbSource& db, const Intrinsics& intrinsics,
                         const io::AutoStartOptions& options, std::unique_ptr<io::SimAhrs> sim_ahrs);
  PoseSourceStats stats() const override { return stats_; }
  bool locating() const override {
    return (auto_start_ || gps_start_) && (!tracker_->started() || last_.status == TrackStatus::kLost);
  }
  const char* takeNotice() override {
    const char* n = notice_;
    notice_ = nullptr;
    return n;
  }
  bool stateUrgent() const override { return !tracker_ || !tracker_->started() || last_.status == TrackStatus::kLost; }
  const char* name() const override { return "tracker"; }
  const char* state() const override { return state_; }
  int process(const FrameSlot& frame, const AutopilotState& autopilot, PoseEstimate* out) override;

  // Autopilot attitude older than this is not used (ms).
  double max_attitude_age_ms = 100.0;
  // model.origin: each new GPS fix (GPS_RAW_INT, 3D) goes to the tracker once, on the first frame
  // after it that is at most max_gps_age_ms younger (a fix 250 ms old is 1.3 m behind at 5 m/s);
  // uere_m turns HDOP / VDOP into metres when the autopilot sends no h_acc / v_acc.
  void setGpsOrigin(const Geodetic& origin) { gps_origin_.emplace(origin); }
  double max_gps_age_ms = 250.0;
  double gps_uere_m = 3.0;
  std::uint64_t gpsFixesUsed() const { return gps_fixes_; }
  const TrackOutput& last() const { return last_; }
  std::uint64_t attitudeFramesUsed() const { return attitude_frames_; }
  // The scatter of the attitude increments the tracker was given (consecutive frames with a fresh
  // attitude; no longer followed once warned), and whether the node has warned that it is too much
  // for ekf.attitude_increment_std_deg (watchAttitudeNoise()).
  const IncrementScatter& attitudeIncrementScatter() const { return attitude_scatter_; }
  bool warnedNoisyAhrs() const { return warned_noisy_ahrs_; }
  const io::AutoStart* autoStart() const { return auto_start_.get(); }
  // Why the localizer refused its last frame (pose.init auto), for logs and tests.
  const char* lastLocateReason() const { return auto_start_ ? auto_start_->lastReason() : ""; }
  // The thread that reloads a lost tracker's tiles (running with a tile set around an estimate);
  // tests hold or slow its loads through it.
  io::TileLoader& tileLoader() { return tile_loader_; }

 private:
  bool attitude(const AutopilotState& autopilot, std::int64_t t_ns, Eigen::Matrix3d* level_R_camera) const;
  bool gps(const AutopilotState& autopilot, std::int64_t t_ns, GpsFix* fix);
  bool startAtGps(const AutopilotState& autopilot, std::int64_t t_ns);
  void useAutoStart(std::unique_ptr<io::AutoStart> auto_start);
  void followTiles();
  void swapTiles(std::int64_t t_ns);
  void firstTilesDone(io::TileLoader::Poll polled, std::int64_t t_ns);
  void retryAtGps(const std::string& error, std::int64_t t_ns);
  bool startPending(std::int64_t t_us);
  bool gravity(const FrameSlot& frame, const AutopilotState& autopilot, RollPitchYaw* ahrs);
  void watchAttitudeNoise(const FrameSlot& frame, const Eigen::Matrix3d* level_R_camera, std::int64_t t_attitude_ns);
  int locate(const FrameSlot& frame, const AutopilotState& autopilot, std::int64_t t_us);

  io::SceneData scene_;
  TrackerConfig config_;  // for the start covariance (the map error of map.sigma_m counts there too)
  std::vector<unsigned char> memory_;
  Arena arena_;
  std::unique_ptr<Tracker> tracker_;  // large (fixed-capacity members): on the heap, once
  Intrinsics intrinsics_;
  UpAxis up_ = UpAxis::kPosZ;
  OutputFrames frames_;
  std::unique_ptr<io::AutoStart> auto_start_;
  std::unique_ptr<io::SimAhrs> sim_ahrs_;
  // The first GPS fix's AutoStart while the loader thread initializes it (the frame thread does not
  // touch it until the loader's poll() says kStarted; then it becomes auto_start_).
  std::unique_ptr<io::AutoStart> starting_;
  // Declared after auto_start_ and starting_, so destroyed (stopped, joined) before the AutoStart it loads into.
  io::TileLoader tile_loader_;
  struct GpsStart {  // setAutoStartAtGps's arguments, until the first fix's tiles are in
    io::LocateDbSource db;
    Intrinsics intrinsics;
    io::AutoStartOptions options;
    std::int64_t tried_gps_ns = 0, retry_after_ns = 0;
    double north_m = 0, east_m = 0;  // the fix the tiles are loading around
  };
  std::unique_ptr<GpsStart> gps_start_;
  const char* notice_ = nullptr;  // a string literal for takeNotice()
  bool has_tracked_ = false;      // last_tracked_ is set: a lost tracker's tiles follow it
  Pose last_tracked_;
  RollPitchYaw sim_rpy_;
  std::uint64_t sim_rpy_sequence_ = ~std::uint64_t(0);
  PoseSourceStats stats_;
  Pose start_pose_;
  bool pending_start_ = false, started_once_ = false, relocalized_ = false;
  // After a localizer (re)start the located frame's pose goes out, the next kSettleFrames frames'
  // do not: the tracker's restart transient (its velocity is unknown) accepts poses centimetres
  // off with a millimetre covariance (Castle-simu: 21.9 mm sent with sigma 1.1 mm, quality 89, the
  // frame after the restart), which an autopilot would fuse as a jump; docs/TRACKER.md saw up to 3
  // such frames in mapfix-track.
  static constexpr int kSettleFrames = 3;
  int hold_frames_ = 0;
  TrackOutput last_;
  std::uint64_t attitude_frames_ = 0;
  // mapfix-track's noisy --ahrs warning, on the autopilot's attitude stream: averaged as the
  // advised ekf.attitude_increment_window = 30 would, said once (watchAttitudeNoise()).
  IncrementScatter attitude_scatter_{30.0};
  std::uint64_t attitude_scatter_sequence_ = 0;  // the frame of the last attitude in attitude_scatter_
  std::int64_t attitude_scatter_stamp_ns_ = 0;   // that attitude's ATTITUDE time stamp
  int reused_attitudes_ = 0;  // increments from one ATTITUDE message to the same one (a slow stream)
  bool warned_noisy_ahrs_ = false;
  std::optional<LocalNed> gps_origin_;
  std::int64_t last_gps_ns_ = 0;  // the autopilot time stamp of the last fix used
  std::uint64_t gps_fixes_ = 0;
  // States set in more than one place are one pointer: the node compares state() by address.
  static constexpr const char* kLocating = "tracker: locating (no pose yet)";
  static constexpr const char* kRelocalizing = "tracker: lost, relocalizing";
  static constexpr const char* kWaiting = "tracker: waiting for an initial pose";
  static constexpr const char* kWaitingGps = "tracker: waiting for a GPS fix (tiles)";
  static constexpr const char* kLoadingTiles = "tracker: loading the tiles at the first GPS fix";
  const char* state_ = kWaiting;
};

}  // namespace mapfix::node
