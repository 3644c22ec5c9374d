#pragma once
// mapfix-eval's library: read a tracker's poses CSV and a ground-truth CSV (both camera_T_model,
// camera x right, y down, z forward), match them by frame number, and compute the accuracy and
// latency figures of docs/EVAL.md. Allocates freely; never used on the frame path.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mapfix/geometry/pose.hpp"

namespace mapfix::io {

// One row of mapfix-track's output: frame,status,r11,r12,r13,tx,r21,...,tz,track_ms[,...].
struct PoseRow {
  std::int64_t frame = 0;
  std::string status;      // tracked | predicted | lost | init
  Pose camera_T_model;     // all NaN when the row's pose fields are empty or "nan"
  double track_ms = -1.0;  // < 0 when the column is absent or empty
  int line = 0;            // 1-based line in its file, for messages
};

// One row of a ground-truth CSV: frame,r11,r12,r13,tx,...,tz.
struct TruthRow {
  std::int64_t frame = 0;
  Pose camera_T_model;
  int line = 0;
};

// Columns are found by header name, so extra columns and any order are accepted. On failure the
// message is "FILE:LINE: what is wrong" and false is returned.
bool readPosesCsv(const std::string& path, std::vector<PoseRow>* rows, std::string* error);
bool readTruthCsv(const std::string& path, std::vector<TruthRow>* rows, std::string* error);
// The same on text already in memory (`name` stands for the file in messages).
bool parsePosesCsv(const std::string& text, const std::string& name, std::vector<PoseRow>* rows,
                   std::string* error);
bool parseTruthCsv(const std::string& text, const std::string& name, std::vector<TruthRow>* rows,
                   std::string* error);

struct FrameError {
  std::int64_t frame = 0;
  std::string status;
  double position_m = 0.0;    // distance between the camera centres
  double rotation_deg = 0.0;  // angle of R_est^T R_true
  Eigen::Vector3d centre_est_model = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_true_model = Eigen::Vector3d::Zero();
};

struct ErrorStats {
  std::size_t count = 0;
  double median = 0.0;
  double rmse = 0.0;
  double max = 0.0;
};

struct EvalSummary {
  std::size_t pose_rows = 0;
  std::size_t truth_rows = 0;
  std::map<std::string, std::size_t> status_counts;  // tracked, predicted, lost, init (all present)
  std::vector<FrameError> frames;                    // matched frames that report a pose
  std::vector<std::int64_t> missing_in_truth;        // pose rows without a truth row
  std::vector<std::int64_t> missing_in_poses;        // truth rows without a pose row
  std::size_t lost_or_no_pose = 0;                   // matched rows without a finite pose
  std::vector<std::int64_t> no_pose_frames;          // those rows' frame numbers
  ErrorStats position_m;                             // over `frames`
  ErrorStats rotation_deg;
  ErrorStats tracked_position_m;  // over the `tracked` frames only
  ErrorStats tracked_rotation_deg;
  std::size_t track_ms_count = 0;
  double track_ms_median = 0.0;
  double track_ms_p99 = 0.0;  // nearest rank
};

// Median (mean of the two middle values for an even count), RMSE and max of `values`.
ErrorStats errorStats(std::vector<double> values);
// Nearest-rank percentile (0 < q <= 1) of `values`; 0 for none.
double percentile(std::vector<double> values, double q);

EvalSummary evaluate(const std::vector<PoseRow>& poses, const std::vector<TruthRow>& truth);

std::string summaryJson(const EvalSummary& summary);
std::string summaryText(const EvalSummary& summary);

// The plot: a top view of the estimated and true camera centres (the two model axes other than
// `up_axis`, 0..2; pass -1 to use the two axes along which the truth spreads most), then the
// position and rotation errors over frame number, each frame coloured by status.
std::string plotSvg(const EvalSummary& summary, int up_axis);

}  // namespace mapfix::io
