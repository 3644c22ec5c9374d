#pragma once
// How much an AHRS's frame-to-frame attitude increments scatter: the estimate PoseEkf makes with
// EkfConfig::attitude_increment_window, and the check mapfix-track (on its --ahrs log) and
// mapfix-node (on the autopilot's ATTITUDE stream) make with the window off. White AHRS noise of
// sigma gives increments of variance 2 sigma^2 and second differences (an increment minus the one
// before) of 6 sigma^2, while a smooth motion changes its increment little from frame to frame: a
// third of the second differences' mean square estimates the increment's variance per axis. The
// motion's own change of rate counts too (Castle-simu's exact attitude: 0.04 degree).
// Fixed-size state, no allocation: usable on the frame path.
#include <Eigen/Core>

namespace mapfix {

struct EkfConfig;  // ekf.hpp, which holds an IncrementScatter

class IncrementScatter {
 public:
  // Averaged over `window` samples (each weighs 1 / min(samples, window), so the first `window`
  // samples are a plain mean and later ones an exponential average); 0: a plain mean of all.
  explicit IncrementScatter(double window = 0.0) : window_(window) {}
  // The next increment (logSO3(before^T after), as PoseEkf::predictWithAttitude); a sample once an
  // increment came before it.
  void addIncrement(const Eigen::Vector3d& increment);
  // The next attitude (level_R_camera); an increment once an attitude came before it.
  void addAttitude(const Eigen::Matrix3d& level_R_camera);
  // A gap (a frame without attitude, a restart): the next increment follows no earlier one; the
  // estimate stays.
  void breakChain() { have_previous_attitude_ = have_previous_increment_ = false; }
  int samples() const { return samples_; }
  double varianceRad2() const { return variance_; }  // 0 without a sample
  double stdRad() const;

 private:
  double window_ = 0.0;
  Eigen::Matrix3d previous_attitude_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d previous_increment_ = Eigen::Vector3d::Zero();
  bool have_previous_attitude_ = false, have_previous_increment_ = false;
  int samples_ = 0;
  double variance_ = 0.0;
};

// With ekf.attitude_increment_window = 0 the prediction takes each AHRS increment as good to
// ekf.attitude_increment_std_rad. An AHRS whose increments scatter by more puts the predicted
// lines off by more than the gate allows and right poses are refused (docs/TRACKER.md "Frames left
// predicted by a noisy --ahrs"). The bound is kNoisyAhrsFactor times that std: Castle-simu's 40
// frames track at a scatter of 0.28 degree (39 of 40) and not at 0.42 (16 of 40); the simulator's
// campus and corridor flights scatter by 0.16 degree. True when the window is off, the scatter has
// at least `min_samples` samples and exceeds the bound.
constexpr double kNoisyAhrsFactor = 2.0;
bool ahrsTooNoisyForIncrementStd(const EkfConfig& config, const IncrementScatter& scatter, int min_samples);

// The samples the check waits for. A log known whole before the first frame (mapfix-track) decides
// on what it has (frames 1-5 give 3). A stream (mapfix-node) decides while it comes, once, and a
// motion that starts or stops turning at once is one large sample: Castle-simu's fastest increment,
// 2.1 degrees a frame, starting from rest is (2.1)^2 / 9 = 0.49 degree^2 per axis, five times the
// 0.3 degree bound's 0.09. Over 20 samples up to three such steps stay under the bound. (Castle-simu
// itself, exact and played forward and back by the node: 0.04 degree over 58 samples, its largest
// sample 0.0025 degree^2.)
constexpr int kNoisyAhrsLogSamples = 3;
constexpr int kNoisyAhrsStreamSamples = 20;

}  // namespace mapfix
