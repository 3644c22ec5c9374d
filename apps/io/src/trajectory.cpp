#include "mapfix/io/trajectory.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"

namespace mapfix::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Phase in [0, 1] of frame i of n.
double phase(int i, int n) { return n > 1 ? double(i) / double(n - 1) : 0.0; }

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  return out;
}

bool parseNumber(const std::string& text, double* value) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(begin, &end);
  while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  return end != begin && end != nullptr && *end == '\0' && errno == 0 && std::isfinite(*value);
}

// One data row; false with a message on a malformed one.
bool parseRow(const std::vector<std::string>& f, TrajectoryRow* row, std::string* what) {
  if (f.size() != 13) {
    *what = "expected 13 fields (frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz), got " + std::to_string(f.size());
    return false;
  }
  double v[13];
  for (int i = 0; i < 13; ++i) {
    if (!parseNumber(f[std::size_t(i)], &v[i])) {
      *what = "field " + std::to_string(i + 1) + " is not a finite number: '" + f[std::size_t(i)] + "'";
      return false;
    }
  }
  if (v[0] != std::floor(v[0])) {
    *what = "frame is not an integer";
    return false;
  }
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) {
    r.row(i) << v[1 + 4 * i], v[2 + 4 * i], v[3 + 4 * i];
    t[i] = v[4 + 4 * i];
  }
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6) || !(r.determinant() > 0)) {
    *what = "the rotation is not orthonormal with determinant +1 (within 1e-6)";
    return false;
  }
  row->frame = std::int64_t(v[0]);
  row->camera_T_model = Pose(orthonormalize(r), t);
  return true;
}

}  // namespace

Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up, double roll_rad) {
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

std::vector<TrajectoryRow> campusFlight(int frames) {
  std::vector<TrajectoryRow> out;
  for (int i = 0; i < frames; ++i) {
    const double s = phase(i, frames);
    const double azimuth = (-140.0 + 120.0 * s) * kDeg;
    const double radius = 66.0 + 3.0 * std::sin(2 * kPi * s);
    const double altitude = 40.0 + 3.0 * std::sin(3 * kPi * s + 0.5);
    const Eigen::Vector3d eye(radius * std::cos(azimuth), radius * std::sin(azimuth), altitude);
    // Aim between the camera and the campus centre: the near buildings fill the view 45-52 m away.
    const Eigen::Vector3d target(0.45 * eye.x() + 4.0 * std::sin(5 * kPi * s), 0.45 * eye.y() + 4.0 * std::cos(4 * kPi * s),
                                 8.0 + 3.0 * std::sin(7 * kPi * s));
    const double roll = (7.0 * std::sin(2 * kPi * 2.3 * s) + 2.0 * std::sin(2 * kPi * 7.1 * s + 1.0)) * kDeg;
    out.push_back({i, lookAt(eye, target, Eigen::Vector3d::UnitZ(), roll)});
  }
  return out;
}

std::vector<TrajectoryRow> corridorWalk(int frames) {
  std::vector<TrajectoryRow> out;
  for (int i = 0; i < frames; ++i) {
    const double s = phase(i, frames);
    const Eigen::Vector3d eye(2.0 + 24.0 * s, 0.25 * std::sin(2 * kPi * 1.5 * s), 1.6 + 0.03 * std::sin(2 * kPi * 12 * s));
    const double yaw = 25.0 * kDeg * std::sin(2 * kPi * 1.2 * s);
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), -0.08 + 0.05 * std::sin(2 * kPi * s));
    const double roll = 2.0 * kDeg * std::sin(2 * kPi * 3.0 * s);
    out.push_back({i, lookAt(eye, target, Eigen::Vector3d::UnitZ(), roll)});
  }
  return out;
}

std::vector<TrajectoryRow> builtInFlight(const std::string& scene, int frames) {
  if (scene == "campus") return campusFlight(frames);
  if (scene == "corridor") return corridorWalk(frames);
  return {};
}

bool parseTrajectoryCsv(const std::string& text, const std::string& name, std::vector<TrajectoryRow>* rows,
                        std::string* error) {
  std::stringstream ss(text);
  std::string line;
  int line_no = 0;
  bool first_content = true;
  while (std::getline(ss, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const std::vector<std::string> fields = splitCsv(line);
    double ignored = 0;
    if (first_content && !fields.empty() && !parseNumber(fields[0], &ignored)) {
      first_content = false;  // header
      continue;
    }
    first_content = false;
    TrajectoryRow row;
    std::string what;
    if (!parseRow(fields, &row, &what)) {
      *error = name + ":" + std::to_string(line_no) + ": " + what;
      return false;
    }
    rows->push_back(row);
  }
  if (rows->empty()) {
    *error = name + ": no poses";
    return false;
  }
  return true;
}

bool readTrajectoryCsv(const std::string& path, std::vector<TrajectoryRow>* rows, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseTrajectoryCsv(buffer.str(), path, rows, error);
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

}  // namespace mapfix::io
