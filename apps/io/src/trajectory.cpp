#include "mapfix/io/trajectory.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>

#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/eval.hpp"
#include "mapfix/sim/random.hpp"

namespace mapfix::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

}  // namespace

Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
            double roll_rad) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(up).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d camera_R_model;
  camera_R_model.row(0) = right.transpose();
  camera_R_model.row(1) = down.transpose();
  camera_R_model.row(2) = forward.transpose();
  // A frame rotation about the optical axis: the FRD body rolls by +roll (right side down).
  camera_R_model = frameRotZ(roll_rad) * camera_R_model;
  return Pose(camera_R_model, -camera_R_model * eye);
}

namespace {

// A smooth, seed-deterministic wobble: a sum of sinusoids whose phases come from the seed. Real
// vehicles move smoothly, so a few low frequencies look like a pilot (or a walker) and keep the
// per-frame motion bounded: |d/dt| <= sum of 2 pi f a.
class Wobble {
 public:
  Wobble(SimRandom* random, std::initializer_list<std::pair<double, double>> amplitude_hz) {
    for (const auto& [a, hz] : amplitude_hz) terms_.push_back({a, hz, 2 * kPi * random->uniform01()});
  }
  double operator()(double t_s) const {
    double v = 0;
    for (const Term& k : terms_) v += k.amplitude * std::sin(2 * kPi * k.hz * t_s + k.phase);
    return v;
  }
  // The integral from 0 to t of the wobble (zero at t = 0).
  double integral(double t_s) const {
    double v = 0;
    for (const Term& k : terms_) {
      const double w = 2 * kPi * k.hz;
      v += k.amplitude / w * (std::cos(k.phase) - std::cos(w * t_s + k.phase));
    }
    return v;
  }

 private:
  struct Term {
    double amplitude, hz, phase;
  };
  std::vector<Term> terms_;
};

// camera_T_model looking along yaw (about +z from +x) and pitch (positive up), then rolled.
Pose lookAlong(const Eigen::Vector3d& eye, double yaw_rad, double pitch_rad, double roll_rad) {
  const Eigen::Vector3d forward(std::cos(pitch_rad) * std::cos(yaw_rad),
                                std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad));
  return lookAt(eye, eye + forward, Eigen::Vector3d::UnitZ(), roll_rad);
}

}  // namespace

std::vector<TrajectoryRow> campusFlight(int frames, double fps, std::uint64_t seed) {
  SimRandom random(seed ^ 0xF11647ull);
  // Ground speed 5.5 +- 1.5 m/s along an orbit of 84 +- 2.5 m radius around the campus centre, so
  // the nearest facade stays 30-60 m away; altitude 36-42 m; start azimuth from the seed.
  const double radius0 = 84.0, azimuth0 = (-150.0 + 60.0 * random.uniform01()) * kDeg;
  const Wobble speed(&random, {{1.5, 0.08}}), radius(&random, {{2.5, 0.05}}),
      altitude(&random, {{3.0, 0.04}});
  const Wobble aim_x(&random, {{3.0, 0.07}}), aim_y(&random, {{3.0, 0.06}});
  // Unstabilized camera: roll of a few degrees (two frequencies) and a pitch wobble.
  const Wobble roll(&random, {{3.0 * kDeg, 0.35}, {1.5 * kDeg, 0.9}}), pitch(&random, {{1.5 * kDeg, 0.5}});
  std::vector<TrajectoryRow> out;
  for (int i = 0; i < frames; ++i) {
    const double t = double(i) / fps;
    const double azimuth = azimuth0 + (5.5 * t + speed.integral(t)) / radius0;
    const double r = radius0 + radius(t);
    const Eigen::Vector3d eye(r * std::cos(azimuth), r * std::sin(azimuth), 39.0 + altitude(t));
    // Aim a quarter of the way to the centre, 8 m up: looking down about 25 degrees.
    const Eigen::Vector3d target(0.25 * eye.x() + aim_x(t), 0.25 * eye.y() + aim_y(t), 8.0);
    const Pose aimed = lookAt(eye, target, Eigen::Vector3d::UnitZ(), roll(t));
    const Eigen::Matrix3d camera_R_model = frameRotX(pitch(t)) * aimed.rotation;
    out.push_back({i, Pose(camera_R_model, -camera_R_model * eye)});
  }
  return out;
}

std::vector<TrajectoryRow> corridorWalk(int frames, double fps, std::uint64_t seed) {
  SimRandom random(seed ^ 0xC0441D0Bull);
  // Walking (or a slow drone): 1.0 +- 0.3 m/s along the corridor from x = 2 m, swaying 0.2 m,
  // eye height 1.55 m with a 2 cm step bob; head yaw +-16, pitch -4 +- 2, roll +-1.5 degrees.
  const Wobble speed(&random, {{0.3, 0.2}}), sway(&random, {{0.2, 0.15}}), bob(&random, {{0.02, 1.8}});
  const Wobble yaw(&random, {{12.0 * kDeg, 0.1}, {4.0 * kDeg, 0.27}}), pitch(&random, {{2.0 * kDeg, 0.2}});
  const Wobble roll(&random, {{1.5 * kDeg, 0.35}});
  std::vector<TrajectoryRow> out;
  for (int i = 0; i < frames; ++i) {
    const double t = double(i) / fps;
    const Eigen::Vector3d eye(2.0 + 1.0 * t + speed.integral(t), sway(t), 1.55 + bob(t));
    out.push_back({i, lookAlong(eye, yaw(t), -4.0 * kDeg + pitch(t), roll(t))});
  }
  return out;
}

int builtInFlightMaxFrames(const std::string& scene, double fps) {
  if (scene == "corridor") return int(std::floor(kCorridorWalkMaxS * fps)) + 1;
  return scene == "campus" ? std::numeric_limits<int>::max() : 0;
}

std::vector<TrajectoryRow> builtInFlight(const std::string& scene, int frames, double fps,
                                         std::uint64_t seed) {
  if (!(fps > 0) || frames > builtInFlightMaxFrames(scene, fps)) return {};
  if (scene == "campus") return campusFlight(frames, fps, seed);
  if (scene == "corridor") return corridorWalk(frames, fps, seed);
  return {};
}

namespace {

bool fromTruth(const std::vector<TruthRow>& truth, const std::string& name, std::vector<TrajectoryRow>* rows,
               std::string* error) {
  if (truth.empty()) {
    *error = name + ": no poses";
    return false;
  }
  for (const TruthRow& t : truth) {
    rows->push_back({t.frame, Pose(orthonormalize(t.camera_T_model.rotation), t.camera_T_model.translation)});
  }
  return true;
}

}  // namespace

// gt.csv is mapfix-eval's ground-truth format: one reader serves both.
bool parseTrajectoryCsv(const std::string& text, const std::string& name, std::vector<TrajectoryRow>* rows,
                        std::string* error) {
  std::vector<TruthRow> truth;
  return parseTruthCsv(text, name, &truth, error) && fromTruth(truth, name, rows, error);
}

bool readTrajectoryCsv(const std::string& path, std::vector<TrajectoryRow>* rows, std::string* error) {
  std::vector<TruthRow> truth;
  return readTruthCsv(path, &truth, error) && fromTruth(truth, path, rows, error);
}

std::string formatTrajectoryCsv(const std::vector<TrajectoryRow>& rows) {
  std::string out = "frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz\n";
  char buf[64];
  for (const TrajectoryRow& r : rows) {
    out += std::to_string(r.frame);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) {
        const double v = j < 3 ? r.camera_T_model.rotation(i, j) : r.camera_T_model.translation[i];
        std::snprintf(buf, sizeof buf, ",%.12g", v);
        out += buf;
      }
    }
    out += '\n';
  }
  return out;
}

SimAhrs::SimAhrs(std::uint64_t seed, double fps, double sigma_deg, double yaw_offset_deg)
    : random_(seed),
      a_(std::exp(-1.0 / (5.0 * fps))),
      bias_sigma_deg_(sigma_deg * std::sqrt(0.99)),
      white_sigma_deg_(0.1 * sigma_deg),
      yaw_offset_deg_(yaw_offset_deg) {
  for (double& b : bias_deg_) b = bias_sigma_deg_ * random_.gaussian();
}

RollPitchYaw SimAhrs::next(const Eigen::Matrix3d& camera_R_model, UpAxis up) {
  double e[3];
  for (int k = 0; k < 3; ++k) {
    bias_deg_[k] = a_ * bias_deg_[k] + std::sqrt(1 - a_ * a_) * bias_sigma_deg_ * random_.gaussian();
    e[k] = bias_deg_[k] + white_sigma_deg_ * random_.gaussian();
  }
  RollPitchYaw r = ahrsFromCameraRModel(camera_R_model, up);
  r.roll_rad += e[0] * kDeg;
  r.pitch_rad += e[1] * kDeg;
  double yaw_deg = r.yaw_rad / kDeg + yaw_offset_deg_ + e[2];
  yaw_deg = yaw_deg > 180 ? yaw_deg - 360 : (yaw_deg <= -180 ? yaw_deg + 360 : yaw_deg);
  r.yaw_rad = yaw_deg * kDeg;
  return r;
}

}  // namespace mapfix::io
