#pragma once
// mapfix-node configuration: built-in defaults (simulator camera, ODOMETRY out), then the config
// file (docs/node.example.json documents every key), then the command line.
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/gpio.hpp"
#include "mapfix/io/auto_start.hpp"
#include "sim_renderer.hpp"

namespace mapfix::node {

enum class OutputMessage { kOdometry, kVisionPositionEstimate };

struct NodeConfig {
  // camera
  std::string camera = "sim";  // sim | v4l2:/dev/videoN | libcamera:ID | files:PATTERN
  hal::CameraConfig capture;
  double nominal_fps = 30.0;  // frame times of a replay at camera.fps 0 (sequence / nominal_fps)
  double fx = 700, fy = 700, cx = 320, cy = 240;  // pinhole intrinsics, pixels
  double dist[5] = {0, 0, 0, 0, 0};               // k1 k2 p1 p2 k3
  // camera-to-body mounting: body_R_camera from roll/pitch/yaw (deg, ZYX) and the lever arm
  // (camera centre in the body FRD frame, m).
  double mount_rpy_deg[3] = {0, 0, 0};
  double lever_arm_m[3] = {0, 0, 0};
  // model
  std::string model_file, database_file;
  std::string model_up = "+z";  // the model's up axis: +x -x +y -y +z -z (+y for ViSP's .cao scenes)
  // model.origin: the geodetic position of the model's origin (alt_m in the datum of the
  // autopilot's fixes: ellipsoid height when it sends alt_ellipsoid); given, GPS fixes are fused.
  bool has_origin = false;
  double origin_lat_deg = 0, origin_lon_deg = 0, origin_alt_m = 0;
  // pose source: "tracker" or "none". pose.init "pose": the tracker starts from init_pose (4x4 or
  // ViSP .pos of camera_T_model; empty with the simulator: the flight's first pose) and stays
  // lost once lost; "auto": the localizer (database_file, pose.db or model.database) finds the
  // first pose and a new one whenever the tracker is lost.
  std::string pose_source = "tracker";
  std::string pose_init = "pose";
  std::string init_pose_file;
  // pose.tracker_config: a mapfix-track --config file (docs/TRACKER.md keys, e.g. the survey's
  // map.sigma_m for a map that is not an exact CAD model); empty: mapfix-track's defaults.
  std::string tracker_config_file;
  // pose.locate: the localizer's settings (io::AutoStartOptions: the library's defaults, or the Castle
  // eval's where stricter). time_budget_ms not given: half the camera's frame period (camera.fps > 0),
  // so an attempt, its line features and the tracking of a located frame fit in one frame period.
  io::AutoStartOptions locate;
  bool locate_budget_given = false;
  // pose.near (--near N,E[,R]): the position estimate a tile set (pose.db a tile prefix or
  // directory) is loaded around: north, east in the model's level frame (m), and the radius whose
  // tiles are loaded (not given: half a tile). Without it and with model.origin, the first 3D GPS
  // fix is the estimate (the tiles are loaded then, not at start-up); with neither, every tile.
  bool near_set = false;
  double near_north_m = 0, near_east_m = 0, near_radius_m = -1;
  // simulator camera (camera "sim")
  SimOptions sim;
  // output
  OutputMessage output = OutputMessage::kOdometry;
  std::uint8_t odometry_frame = 1;  // MAV_FRAME_LOCAL_NED (1) or LOCAL_FRD (20)
  // link
  std::string uart;  // empty (or "none" on the command line): no autopilot link
  std::uint32_t baud = 921600;
  std::uint8_t sysid = 1, compid = 197;  // MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
  double heartbeat_hz = 1.0;
  double health_hz = 1.0;
  // gpio
  std::string gpio_chip;
  int trigger_line = -1, strobe_line = -1;
  std::uint32_t pulse_us = 100;
  // threads and buffers
  int capture_cpu = 0, process_cpu = 1;
  int ring_slots = 4;
  int threads = 2;              // 2: capture and processing threads; 1: both in one loop (benchmarks)
  bool drop_when_full = true;   // false: capture waits for a free slot (replays, benchmarks)
  // run control
  std::uint64_t frames = 0;  // 0 = until a signal
  std::string gt_out;
  std::string config_file;
};

// Reads a JSON configuration over `cfg`; false with *error ("FILE: line L: ...", or an unknown key).
bool loadConfigFile(const std::string& path, NodeConfig* cfg, std::string* error);
// Parses argv over `cfg` (loading --config first, wherever it appears); false with *error, or
// with *error empty and *help true for --help.
bool parseCommandLine(int argc, char** argv, NodeConfig* cfg, std::string* error, bool* help);
const char* usage();

}  // namespace mapfix::node
