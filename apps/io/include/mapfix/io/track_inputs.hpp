#pragma once
// The inputs the command-line programs share: intrinsics from a flag or a camera file, initial
// poses, AHRS logs and frame lists. Every parser reports what is wrong and where (file:line).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapfix/fuse/increment_scatter.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/rotation.hpp"

namespace mapfix::io {

// "fx,fy,cx,cy[,k1,k2,p1,p2,k3]" (OpenCV's distortion order). Width and height stay 0.
bool parseIntrinsics(const std::string& text, Intrinsics* out, std::string* error);
// A ViSP .xml <camera> block (px, py, u0, v0; kud as k1 when present), or YAML/JSON with
// fx, fy, cx, cy and optional k1, k2, p1, p2, k3, width, height keys.
bool loadCameraFile(const std::string& path, Intrinsics* out, std::string* error);

// A 4x4 camera_T_model in text (16 numbers, row major; a last row other than 0 0 0 1 is refused),
// or a ViSP .pos file (tx ty tz then theta-u), chosen by the extension.
bool loadInitPose(const std::string& path, Pose* camera_T_model, std::string* error);

struct AhrsSample {
  int frame = 0;
  RollPitchYaw rpy_rad;
};
// CSV `frame,roll_deg,pitch_deg,yaw_deg` with a header line.
bool loadAhrsCsv(const std::string& path, std::vector<AhrsSample>* out, std::string* error);

// How much an AHRS log's frame-to-frame attitude increments scatter (IncrementScatter, a plain mean
// of its samples), over the log before the first frame: mapfix-track compares it with the fixed
// ekf.attitude_increment_std_deg (ahrsTooNoisyForIncrementStd): a log noisier than that gets its
// right poses refused by the gate. A sample is three consecutive rows with consecutive frame
// numbers within [first, last] (the frames tracked).
IncrementScatter ahrsIncrementScatter(const std::vector<AhrsSample>& samples, int first, int last);

struct GpsSample {
  int frame = 0;
  Eigen::Vector3d p_level = Eigen::Vector3d::Zero();  // north, east, down (m) in the model's level frame
  double sigma_h_m = 0.0;
  double sigma_v_m = 0.0;
};
// CSV `frame,north_m,east_m,down_m,sigma_h_m,sigma_v_m` with a header line (mapfix-sim's gps.csv):
// the camera centre in the model's level frame (levelRModel(up), origin at the model origin).
// Rows with another count of numbers, a sigma <= 0 or frames that do not increase are errors.
bool loadGpsCsv(const std::string& path, std::vector<GpsSample>* out, std::string* error);

struct FrameRef {
  int number = 0;  // the number the pattern was filled with, or the index in the directory
  std::string path;
};
// A printf pattern with one integer conversion (dir/Image_%04d.pgm) over [first, last] (last < 0:
// until the first missing file), or a directory of .pgm/.png files in name order.
bool listFrames(const std::string& pattern, int first, int last, std::vector<FrameRef>* out,
                std::string* error);

}  // namespace mapfix::io
