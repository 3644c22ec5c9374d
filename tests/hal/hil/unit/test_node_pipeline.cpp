// mapfix-node's pose pipeline: the simulator camera through the rasterizer, the tracker as pose
// source, the output covariance and quality, and the node's steady state without heap allocation.
#include <unistd.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "alloc_counter.hpp"
#include "castle_sim_frames.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/hal/sim_camera.hpp"
#include "mapfix/sim/post_effects.hpp"
#include "mapfix_test.hpp"
#include "node.hpp"
#include "node_setup.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {
double rotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return logSO3(a * b.transpose()).norm() * 180.0 / M_PI;
}
double centreErrorM(const Pose& a, const Pose& b) { return (a.originOfInverse() - b.originOfInverse()).norm(); }
}  // namespace

TEST_CASE("sim camera: the built-in scene rendered at the flight's poses, no allocation per frame") {
  NodeConfig cfg = simConfig();
  SimFrames sim(cfg);
  REQUIRE(sim.parts.renderer->frameCount() == 300);
  REQUIRE(sim.render(0));
  // A real picture, not a blank or a pattern: the corridor has many grey levels.
  int histogram[256] = {};
  for (std::uint8_t v : sim.pixels) ++histogram[v];
  int levels = 0;
  for (int h : histogram) levels += h > 50;
  CHECK(levels > 60);
  const std::uint64_t first = imageChecksum(sim.slot.luma);
  std::size_t allocs = 0;
  bool rendered = true;
  {
    test::AllocationScope scope;
    for (std::uint64_t k = 1; k < 20; ++k) rendered &= sim.render(k);
    allocs = scope.count();
  }
  CHECK(rendered);
  CHECK(allocs == 0);
  CHECK(imageChecksum(sim.slot.luma) != first);  // the camera moved
  const Pose& truth = sim.parts.renderer->flight()[19].camera_T_model;
  CHECK(sim.slot.camera_T_model_truth.translation == truth.translation);
  // Frame 0 again: the same bytes (the noise follows the frame index).
  REQUIRE(sim.render(0));
  CHECK(imageChecksum(sim.slot.luma) == first);
  Pose unused;
  CHECK(sim.parts.renderer->render(300, 0, sim.slot.luma, &unused) < 0);
}

TEST_CASE("tracker pose source: tracks the simulated Castle-simu flight from its first pose, no allocation per frame") {
  const int n = 90;  // forward, back past the start, forward again
  std::unique_ptr<SimFrames> frames = castleFrames();
  if (!frames) return;
  SimFrames& sim = *frames;
  auto* source = dynamic_cast<TrackerPoseSource*>(sim.parts.poses.get());
  REQUIRE(source != nullptr);
  AutopilotState no_attitude;
  int poses = 0, first_relocalized = 0, later_relocalized = 0, bad_quality = 0;
  double max_centre_m = 0, max_rot_deg = 0;
  std::size_t steady_allocs = 0;
  for (int k = 0; k < n; ++k) {
    REQUIRE(sim.render(std::uint64_t(k)));
    PoseEstimate est;
    const std::size_t before = test::threadAllocationCount();
    const int r = source->process(sim.slot, no_attitude, &est);
    if (k >= 5) steady_allocs += test::threadAllocationCount() - before;
    REQUIRE(r >= 0);
    if (r == 1) {
      ++poses;
      (k == 0 ? first_relocalized : later_relocalized) += est.relocalized;
      bad_quality += est.quality < 1 || est.quality > 100;
      max_centre_m = std::max(max_centre_m, centreErrorM(est.camera_T_model, sim.slot.camera_T_model_truth));
      max_rot_deg = std::max(max_rot_deg, rotationErrorDeg(est.camera_T_model.rotation, sim.slot.camera_T_model_truth.rotation));
    }
  }
  MESSAGE("tracked " << poses << "/" << n << ", max centre error " << max_centre_m << " m, max rotation error "
                     << max_rot_deg << " deg");
  CHECK(poses >= n * 9 / 10);
  CHECK(steady_allocs == 0);
  CHECK(first_relocalized == 0);  // the first start is not a reset
  CHECK(later_relocalized == 0);
  CHECK(bad_quality == 0);
  // mapfix-track on the same rendered frames: max 2.1 mm, 0.21 degrees (docs/HAL.md); the bound
  // leaves room for the turn-arounds, which the constant-velocity prediction overshoots.
  CHECK(max_centre_m < 0.01);
  CHECK(max_rot_deg < 0.5);
  // A re-initialization is flagged on the first pose after it.
  source->restart(sim.parts.renderer->flight()[n - 1].camera_T_model);
  PoseEstimate est;
  REQUIRE(sim.render(std::uint64_t(n - 1)));
  sim.slot.t_capture_ns = sim.slot.t_frame_ns += 40000000;
  REQUIRE(source->process(sim.slot, no_attitude, &est) == 1);
  CHECK(est.relocalized);
}

TEST_CASE("tracker pose source: the autopilot's attitude reaches the prediction") {
  const int n = 30;
  std::unique_ptr<SimFrames> frames = castleFrames();
  if (!frames) return;
  SimFrames& sim = *frames;
  auto* source = dynamic_cast<TrackerPoseSource*>(sim.parts.poses.get());
  REQUIRE(source != nullptr);
  const Eigen::Matrix3d level_R_model = levelRModel(sim.parts.renderer->scene().up);
  int poses = 0;
  for (int k = 0; k < n; ++k) {
    REQUIRE(sim.render(std::uint64_t(k)));
    const AutopilotState ap = autopilotAttitude(sim);
    const Eigen::Matrix3d ned_R_camera = level_R_model * sim.slot.camera_T_model_truth.rotation.transpose();
    // The conversion back is the camera's attitude, to float precision.
    CHECK(rotationErrorDeg(levelRCameraFromAutopilot(ap, sim.parts.frames), ned_R_camera) < 1e-4);
    PoseEstimate est;
    poses += source->process(sim.slot, ap, &est) == 1;
  }
  CHECK(source->attitudeFramesUsed() == std::uint64_t(n));
  CHECK(poses >= n * 9 / 10);
  // Stale attitude is not used.
  AutopilotState old;
  old.has_attitude = true;
  old.t_attitude_ns = sim.slot.t_capture_ns - 1000000000;
  PoseEstimate est;
  (void)source->process(sim.slot, old, &est);
  CHECK(source->attitudeFramesUsed() == std::uint64_t(n));
}

TEST_CASE("output covariance: first-order propagation agrees with sampling") {
  const double rpy[3] = {2, -20, 5}, lever[3] = {0.1, 0.02, 0.05};
  const OutputFrames frames = makeOutputFrames(rpy, lever, UpAxis::kPosZ);
  const Pose camera_T_model(expSO3(Eigen::Vector3d(0.3, -1.1, 0.4)), Eigen::Vector3d(1.0, -2.0, 8.0));
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << 4e-6, 1e-6, 9e-6, 1e-4, 4e-4, 2.5e-5;
  cov(0, 4) = cov(4, 0) = 1e-5;
  float packed[21];
  outputCovariance(cov, camera_T_model, frames, packed);
  Matrix6d predicted;
  int n = 0;
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) predicted(r, c) = predicted(c, r) = double(packed[n++]);
  }
  const Eigen::LLT<Matrix6d> llt(cov);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const int samples = 20000;
  const Pose mean = nedTBody(camera_T_model, frames);
  const RollPitchYaw a0 = rollPitchYawFromRotation(mean.rotation.transpose());
  Matrix6d sampled = Matrix6d::Zero();
  for (int s = 0; s < samples; ++s) {
    Eigen::Matrix<double, 6, 1> z;
    for (int i = 0; i < 6; ++i) z[i] = normal(rng);
    const Eigen::Matrix<double, 6, 1> e = llt.matrixL() * z;
    Pose p = camera_T_model;
    p.rotation = expSO3(e.head<3>()) * p.rotation;
    p.translation += e.tail<3>();
    const Pose out = nedTBody(p, frames);
    const RollPitchYaw a = rollPitchYawFromRotation(out.rotation.transpose());
    Eigen::Matrix<double, 6, 1> d;
    d << out.translation - mean.translation, a.roll_rad - a0.roll_rad, a.pitch_rad - a0.pitch_rad, a.yaw_rad - a0.yaw_rad;
    sampled += d * d.transpose() / samples;
  }
  // Diagonals within 5 % (20000 samples: 1 % sampling error), correlations within 0.03.
  for (int i = 0; i < 6; ++i) {
    CHECK(predicted(i, i) == doctest::Approx(sampled(i, i)).epsilon(0.05));
    for (int j = 0; j < i; ++j) {
      const double rp = predicted(i, j) / std::sqrt(predicted(i, i) * predicted(j, j));
      const double rs = sampled(i, j) / std::sqrt(sampled(i, i) * sampled(j, j));
      CHECK(std::abs(rp - rs) < 0.03);
    }
  }
}

TEST_CASE("quality from the covariance") {
  auto q = [](double pos_std_m, double rot_std_deg) {
    Matrix6d c = Matrix6d::Zero();
    const double r = rot_std_deg * M_PI / 180.0;
    c.diagonal() << r * r / 3, r * r / 3, r * r / 3, pos_std_m * pos_std_m / 3, pos_std_m * pos_std_m / 3,
        pos_std_m * pos_std_m / 3;
    return int(qualityFromCovariance(c));
  };
  CHECK(q(0.005, 0.05) == 100);
  CHECK(q(0.1, 0.05) == 50);
  CHECK(q(0.01, 1.0) == 50);
  CHECK(q(5.0, 0.05) == 1);
  CHECK(q(0.03, 0.05) < q(0.02, 0.05));
}

namespace {
// Reads each thread's allocation counter after every frame: the difference between frame 10 and
// the last frame is the steady state's allocation count, per thread.
class AllocationProbe final : public NodeProbe {
 public:
  void captured(std::uint64_t n) override { note(n, test::threadAllocationCount(), &capture_first_, &capture_last_); }
  void processed(std::uint64_t n, const PoseEstimate* sent) override {
    note(n, test::threadAllocationCount(), &process_first_, &process_last_);
    poses_ += sent != nullptr;
  }
  std::size_t captureAllocations() const { return capture_last_ - capture_first_; }
  std::size_t processAllocations() const { return process_last_ - process_first_; }
  std::uint64_t poses() const { return poses_; }

 private:
  static void note(std::uint64_t n, std::size_t count, std::size_t* first, std::size_t* last) {
    if (n == 10) *first = count;
    if (n >= 10) *last = count;
  }
  std::size_t capture_first_ = 0, capture_last_ = 0, process_first_ = 0, process_last_ = 0;
  std::uint64_t poses_ = 0;
};

void runNode(int threads) {
  NodeConfig cfg = simConfig();
  if (!castleConfig(&cfg)) {
    MESSAGE("skipped: no ViSP data (scripts/deps.sh data)");
    return;
  }
  cfg.frames = 50;
  cfg.threads = threads;
  cfg.capture.fps = 0;            // as fast as the pipeline goes
  cfg.drop_when_full = false;     // every frame is processed
  cfg.capture_cpu = cfg.process_cpu = -1;
  NodeParts parts;
  std::string error;
  REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
  std::atomic<bool> stop{false};
  Node node(cfg, std::move(parts.camera), std::move(parts.poses), parts.frames, &stop);
  AllocationProbe probe;
  node.setProbe(&probe);
  REQUIRE(node.run() == 0);
  const NodeCounters c = node.counters();
  CHECK(c.frames_in == 50);
  CHECK(c.processed == 50);
  CHECK(c.dropped == 0);
  CHECK(probe.poses() >= 45);
  CHECK(probe.captureAllocations() == 0);
  CHECK(probe.processAllocations() == 0);
}
}  // namespace

TEST_CASE("node steady state: no heap allocation on either thread (2 threads)") { runNode(2); }
TEST_CASE("node steady state: no heap allocation (1 thread)") { runNode(1); }
