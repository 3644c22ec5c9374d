// mapfix-eval's library on small CSVs written here: parsing, error messages with file:line,
// metrics against hand-computed values, missing frames, JSON and SVG output.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/eval.hpp"
#include "mapfix_test.hpp"

namespace {

const char kPoseHeader[] = "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,track_ms\n";
const char kTruthHeader[] = "frame,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz\n";

std::string poseFields(const mapfix::Pose& p) {
  std::string s;
  char buf[64];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), ",%.12f", c < 3 ? p.rotation(r, c) : p.translation(r));
      s += buf;
    }
  }
  return s;
}

// The camera centre of camera_T_model (R, t) is -R^T t: build a pose from a centre.
mapfix::Pose poseAtCentre(const Eigen::Matrix3d& camera_R_model, const Eigen::Vector3d& centre_model) {
  return mapfix::Pose(camera_R_model, -camera_R_model * centre_model);
}

std::string parseError(const std::string& text, bool truth) {
  std::string error;
  std::vector<mapfix::io::PoseRow> poses;
  std::vector<mapfix::io::TruthRow> rows;
  const bool ok = truth ? mapfix::io::parseTruthCsv(text, "t.csv", &rows, &error)
                        : mapfix::io::parsePosesCsv(text, "p.csv", &poses, &error);
  return ok ? "" : error;
}

}  // namespace

TEST_CASE("poses CSV: columns found by name, extra columns and blank pose fields accepted") {
  const mapfix::Pose p(mapfix::expSO3(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  const std::string text =
      std::string(
          "# comment\nframe,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,track_ms,"
          "inliers\r\n") +
      "7,tracked" + poseFields(p) + ",1.25,14\r\n\n8,lost,,,,,,,,,,,,,0.5,0\n";
  std::vector<mapfix::io::PoseRow> rows;
  std::string error;
  REQUIRE(mapfix::io::parsePosesCsv(text, "p.csv", &rows, &error));
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].frame == 7);
  CHECK(rows[0].status == "tracked");
  CHECK(rows[0].track_ms == 1.25);
  CHECK(rows[0].line == 3);
  CHECK((rows[0].camera_T_model.rotation - p.rotation).norm() < 1e-11);
  CHECK((rows[0].camera_T_model.translation - p.translation).norm() < 1e-11);
  CHECK_FALSE(rows[1].camera_T_model.isFinite());
  CHECK(rows[1].line == 5);
}

TEST_CASE("bad files are reported with file:line and what is wrong") {
  const std::string id = poseFields(mapfix::Pose());
  CHECK(parseError("frame,status,r11\n", false).find("p.csv:1: header has no column 'r12'") == 0);
  CHECK(parseError(std::string(kPoseHeader) + "1,tracked" + id + ",1\n2,tracked,1,2\n", false)
            .find("p.csv:3: expected 15 "
                  "fields") == 0);
  CHECK(parseError(std::string(kPoseHeader) + "x1,tracked" + id + ",1\n", false) ==
        "p.csv:2: frame is not an integer: 'x1'");
  CHECK(parseError(std::string(kPoseHeader) + "1,flying" + id + ",1\n", false)
            .find("p.csv:2: status 'flying'") == 0);
  CHECK(parseError(std::string(kPoseHeader) + "1,tracked" + id + ",abc\n", false).find("p.csv:2: track_ms") ==
        0);
  CHECK(parseError(std::string(kPoseHeader) + "1,tracked" + id + ",1\n1,tracked" + id + ",1\n", false) ==
        "p.csv:3: frame 1 appears twice (first on line 2)");
  CHECK(parseError(std::string(kTruthHeader) + "1,2,0,0,0,0,1,0,0,0,0,1,0\n", true)
            .find("t.csv:2: r11..r33 is not a "
                  "rotation") == 0);
  CHECK(parseError(std::string(kTruthHeader) + "1,1,0,0,0,0,1,0,0,0,0,1,zz\n", true) ==
        "t.csv:2: column tz is not a number: 'zz'");
  CHECK(parseError(std::string(kTruthHeader) + "1,,,,,,,,,,,,\n", true)
            .find("t.csv:2: ground truth pose is empty") == 0);
  CHECK(parseError("\n# nothing\n", true) == "t.csv:1: empty file (no header line)");
  std::vector<mapfix::io::TruthRow> rows;
  std::string error;
  CHECK_FALSE(mapfix::io::readTruthCsv("/nonexistent/gt.csv", &rows, &error));
  CHECK(error.find("/nonexistent/gt.csv: cannot open") == 0);
}

TEST_CASE("statistics: median, RMSE, max and nearest-rank percentile by hand") {
  const mapfix::io::ErrorStats s = mapfix::io::errorStats({3.0, 1.0, 4.0, 2.0});
  CHECK(s.count == 4);
  CHECK(s.median == 2.5);
  CHECK(s.rmse == doctest::Approx(std::sqrt(30.0 / 4)));
  CHECK(s.max == 4.0);
  CHECK(mapfix::io::errorStats({5.0, 1.0, 3.0}).median == 3.0);
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  CHECK(mapfix::io::percentile(hundred, 0.99) == 99.0);
  CHECK(mapfix::io::percentile(hundred, 1.0) == 100.0);
  CHECK(mapfix::io::percentile({7.0}, 0.99) == 7.0);
  CHECK(mapfix::io::errorStats({}).count == 0);
}

TEST_CASE("evaluate: known errors, status counts, missing frames both ways, latency") {
  const Eigen::Matrix3d r0 = mapfix::expSO3(Eigen::Vector3d(0.3, -0.5, 0.2));
  const Eigen::Vector3d c0(1.0, 2.0, 3.0);
  std::string truth = kTruthHeader, poses = kPoseHeader;
  // Frames 1..4 in truth; estimates: 1 exact, 2 off by 3 mm along x, 3 rotated 2 degrees about
  // the camera's z (centre kept), 4 lost; frame 5 only in poses; frame 6 only in truth.
  const double deg2 = 2.0 * M_PI / 180.0;
  const mapfix::Pose est[3] = {poseAtCentre(r0, c0), poseAtCentre(r0, c0 + Eigen::Vector3d(0.003, 0, 0)),
                               poseAtCentre(mapfix::expSO3(Eigen::Vector3d(0, 0, deg2)) * r0, c0)};
  const char* status[3] = {"init", "tracked", "predicted"};
  for (int f = 1; f <= 4; ++f) truth += std::to_string(f) + poseFields(poseAtCentre(r0, c0)) + "\n";
  truth += "6" + poseFields(poseAtCentre(r0, c0)) + "\n";
  for (int f = 1; f <= 3; ++f)
    poses +=
        std::to_string(f) + "," + status[f - 1] + poseFields(est[f - 1]) + "," + std::to_string(f) + "\n";
  poses += "4,lost,,,,,,,,,,,,,4\n5,tracked" + poseFields(poseAtCentre(r0, c0)) + ",10\n";
  std::vector<mapfix::io::PoseRow> p;
  std::vector<mapfix::io::TruthRow> t;
  std::string error;
  REQUIRE(mapfix::io::parsePosesCsv(poses, "p", &p, &error));
  REQUIRE(mapfix::io::parseTruthCsv(truth, "t", &t, &error));
  const mapfix::io::EvalSummary s = mapfix::io::evaluate(p, t);
  REQUIRE(s.frames.size() == 3);
  CHECK(s.frames[0].position_m == doctest::Approx(0.0));
  CHECK(s.frames[1].position_m == doctest::Approx(0.003).epsilon(1e-8));
  CHECK(s.frames[2].position_m < 1e-9);
  CHECK(s.frames[2].rotation_deg == doctest::Approx(2.0).epsilon(1e-8));
  CHECK(s.position_m.max == doctest::Approx(0.003).epsilon(1e-8));
  CHECK(s.position_m.rmse == doctest::Approx(0.003 / std::sqrt(3.0)).epsilon(1e-8));
  CHECK(s.rotation_deg.median < 1e-6);
  CHECK(s.tracked_position_m.count == 1);
  CHECK(s.status_counts.at("tracked") == 2);
  CHECK(s.status_counts.at("lost") == 1);
  CHECK(s.status_counts.at("init") == 1);
  CHECK(s.status_counts.at("predicted") == 1);
  CHECK(s.missing_in_truth == std::vector<std::int64_t>{5});
  CHECK(s.missing_in_poses == std::vector<std::int64_t>{6});
  CHECK(s.no_pose_frames == std::vector<std::int64_t>{4});
  CHECK(s.track_ms_count == 5);
  CHECK(s.track_ms_median == 3.0);
  CHECK(s.track_ms_p99 == 10.0);

  const std::string json = mapfix::io::summaryJson(s);
  CHECK(json.find("\"missing_in_truth\": [5]") != std::string::npos);
  CHECK(json.find("\"missing_in_poses\": [6]") != std::string::npos);
  CHECK(json.find("\"status\": {\"init\": 1, \"lost\": 1, \"predicted\": 1, \"tracked\": 2}") !=
        std::string::npos);
  CHECK(json.find("\"max\": 0.003") != std::string::npos);
  const std::string text = mapfix::io::summaryText(s);
  CHECK(text.find("missing in truth (1): 5") != std::string::npos);
  CHECK(text.find("missing in poses (1): 6") != std::string::npos);

  const std::string svg = mapfix::io::plotSvg(s, 1);
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.rfind("</svg>") == svg.size() - 7);
  CHECK(svg.find("x (m, model frame)") != std::string::npos);  // up = y: the top view shows x and z
  CHECK(svg.find("z (m, model frame)") != std::string::npos);
  CHECK(svg.find("Position error") != std::string::npos);
  CHECK(svg.find("error (deg)") != std::string::npos);
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1))
    ++circles;
  CHECK(circles == 3 * 3 + 4);  // three panels of three frames, and the legend's four statuses
}

TEST_CASE("files on disk are read the same way") {
  const std::string path = "mapfix_test_eval_truth.csv";
  {
    std::ofstream out(path);
    out << kTruthHeader << "3" << poseFields(mapfix::Pose()) << "\n";
  }
  std::vector<mapfix::io::TruthRow> rows;
  std::string error;
  CHECK(mapfix::io::readTruthCsv(path, &rows, &error));
  CHECK(rows.size() == 1);
  std::remove(path.c_str());
}
