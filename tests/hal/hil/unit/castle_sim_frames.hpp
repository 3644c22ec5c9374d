#pragma once
// The node's simulator camera on ViSP's Castle-simu flight, frame by frame, with the tracker as pose
// source, and the autopilot attitude it would send: for the node's pipeline tests.
#include <unistd.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"
#include "node.hpp"
#include "node_setup.hpp"

namespace mapfix::node {

// The embedded default: corridor scene and its 300-frame flight, tracker, ODOMETRY.
inline NodeConfig simConfig() { return NodeConfig(); }

// The flight the tracker tracks today (the built-in corridor and campus flights it does not yet at
// the node's defaults, docs/HAL.md): ViSP's Castle-simu model rendered by the simulator along the data
// set's own trajectory (40 poses), played forward and back. px = py = 700, u0 = 320, v0 = 240 are the
// node's default intrinsics.
inline bool castleConfig(NodeConfig* cfg) {
  const std::string castle = test::vispData("mbt-depth/Castle-simu/Models/chateau.cao");
  if (::access(castle.c_str(), R_OK) != 0) return false;
  cfg->model_up = "+y";
  cfg->sim.model_files = {castle};
  cfg->sim.trajectory_file = MAPFIX_CASTLE_GT;
  cfg->sim.frames = 300;
  return true;
}

// Renders frame k of the node's default simulator into a FrameSlot stamped at 30 Hz.
struct SimFrames {
  NodeParts parts;
  std::vector<std::uint8_t> pixels;
  FrameSlot slot;
  explicit SimFrames(const NodeConfig& cfg) {
    std::string error;
    REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
    pixels.assign(std::size_t(cfg.capture.width) * std::size_t(cfg.capture.height), 0);
    slot.luma = ImageU8(pixels.data(), cfg.capture.width, cfg.capture.height);
  }
  bool render(std::uint64_t k) {
    slot.sequence = k;
    slot.t_capture_ns = slot.t_frame_ns = 1000000000 + std::int64_t(k) * 33333333;
    return parts.renderer->render(k, double(k) / 30.0, slot.luma, &slot.camera_T_model_truth) == 0;
  }
};

// The Castle-simu flight's frames with the tracker as pose source (pose.tracker_config: the given
// file when not empty); null (with a message) without ViSP data.
inline std::unique_ptr<SimFrames> castleFrames(const std::string& tracker_config_file = "") {
  NodeConfig cfg = simConfig();
  if (!castleConfig(&cfg)) {
    MESSAGE("skipped: no ViSP data (scripts/deps.sh data)");
    return nullptr;
  }
  cfg.tracker_config_file = tracker_config_file;
  return std::make_unique<SimFrames>(cfg);
}

// The autopilot's body attitude for the rendered frame, as it would report it (ATTITUDE, 5 ms
// before the frame): from the true camera attitude and the mounting, plus `noise_rad` on roll,
// pitch and yaw.
inline AutopilotState autopilotAttitude(const SimFrames& sim, const RollPitchYaw& noise_rad = RollPitchYaw{}) {
  const Eigen::Matrix3d level_R_model = levelRModel(sim.parts.renderer->scene().up);
  const Eigen::Matrix3d ned_R_camera = level_R_model * sim.slot.camera_T_model_truth.rotation.transpose();
  const Eigen::Matrix3d ned_R_body = ned_R_camera * sim.parts.frames.body_T_camera.rotation.transpose();
  const RollPitchYaw rpy = rollPitchYawFromRotation(ned_R_body.transpose());
  AutopilotState ap;
  ap.has_attitude = true;
  ap.roll = float(rpy.roll_rad + noise_rad.roll_rad);
  ap.pitch = float(rpy.pitch_rad + noise_rad.pitch_rad);
  ap.yaw = float(rpy.yaw_rad + noise_rad.yaw_rad);
  ap.t_attitude_ns = sim.slot.t_capture_ns - 5000000;
  return ap;
}

}  // namespace mapfix::node
