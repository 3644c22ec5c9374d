#pragma once
// From a NodeConfig to the node's parts: the camera (the simulator's SceneRenderer for "sim"),
// the pose source (the tracker with its model, intrinsics and initial pose, or none) and the
// output frames. The program and the tests build the node the same way.
#include <memory>
#include <string>

#include "mapfix/hal/camera.hpp"
#include "node_config.hpp"
#include "pose_output.hpp"
#include "pose_source.hpp"
#include "sim_renderer.hpp"

namespace mapfix::node {

struct NodeParts {
  std::unique_ptr<SceneRenderer> renderer;  // camera "sim" only; must outlive `camera`
  std::unique_ptr<hal::CameraSource> camera;
  std::unique_ptr<PoseSource> poses;
  OutputFrames frames;
};

Intrinsics configuredIntrinsics(const NodeConfig& cfg);
// False with *error ("what: why") when a part cannot be made.
// The localizer's options for pose.init auto: pose.locate, and without pose.locate.time_budget_ms
// half the camera's frame period (camera.fps > 0; none for a replay at fps 0).
io::AutoStartOptions localizerOptions(const NodeConfig& cfg);
bool makeNodeParts(const NodeConfig& cfg, NodeParts* parts, std::string* error);

}  // namespace mapfix::node
