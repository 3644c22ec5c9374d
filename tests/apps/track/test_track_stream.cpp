// mapfix-track on Castle-simu frames 1-5 reported "tracked 1, predicted 4" without --preload
// (session 11). The cause is not streaming: a streamed run and a preloaded one write the same rows
// (but the time column), and the frames are left `predicted` by the --ahrs log that run used (1
// degree of white noise per frame, the localizer eval's), whose increments the default filter
// trusts to 0.15 degree. mapfix-track now says so before the first frame and in its summary.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../locate/cli_support.hpp"

namespace mapfix {
namespace {

constexpr int kFrames = 5;
constexpr char kWarning[] = "mapfix-track: warning: --ahrs ";

// The truth's attitude with white noise of `noise_deg` on roll, pitch and yaw (uniform, the same
// on every standard library), yaw off by 40 degrees as writeCastleAhrs.
void writeNoisyCastleAhrs(const std::vector<io::TrajectoryRow>& truth, double noise_deg,
                          const std::string& path) {
  std::uint64_t state = 7;
  auto noise = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (2.0 * double(state >> 11) / double(1ULL << 53) - 1.0) * std::sqrt(3.0) * noise_deg;
  };
  std::ofstream ahrs(path);
  ahrs << "frame,roll_deg,pitch_deg,yaw_deg\n";
  constexpr double kDeg = 57.29577951308232;
  for (const io::TrajectoryRow& row : truth) {
    const RollPitchYaw a = ahrsFromCameraRModel(row.camera_T_model.rotation, UpAxis::kPosY);
    ahrs << row.frame << "," << a.roll_rad * kDeg + noise() << "," << a.pitch_rad * kDeg + noise() << ","
         << a.yaw_rad * kDeg + 40.0 + noise() << "\n";
  }
}

// A track CSV's rows without the track_ms column (the 15th): what the tracker decided.
std::vector<std::string> rowsWithoutTime(const std::string& csv) {
  std::vector<std::string> rows;
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell, row;
    for (int column = 0; std::getline(ss, cell, ','); ++column) {
      if (column != 14) row += cell + ",";
    }
    rows.push_back(row);
  }
  return rows;
}

int countStatus(const std::vector<test::PoseRow>& rows, const std::string& status) {
  int n = 0;
  for (const test::PoseRow& r : rows) n += r.status == status ? 1 : 0;
  return n;
}

struct TrackRun {
  std::string output;
  std::vector<test::PoseRow> rows;
};

TrackRun trackCastle(const test::TempDir& dir, const std::string& extra) {
  TrackRun r;
  const std::string csv = dir.path + "/track.csv";
  const std::string command = test::exe("mapfix-track") + test::castleModelArgs() + " --frames " +
                              test::castleDir() + "/Images/Image_%04d.pgm --first 1 --last " +
                              std::to_string(kFrames) + " --init-pose " + test::castleDir() +
                              "/CameraPose/Camera_001.txt --quiet --out " + csv + extra;
  REQUIRE(test::run(command, &r.output) == 0);
  r.rows = test::readPoseRows(csv);
  REQUIRE(r.rows.size() == std::size_t(kFrames));
  return r;
}

}  // namespace

TEST_CASE("mapfix-track: streamed and preloaded frames track alike; a noisy --ahrs is named as the cause") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-track").c_str(), X_OK) == 0, "build mapfix-track first");
  test::TempDir dir;
  std::vector<io::TrajectoryRow> truth;
  std::string error;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  const std::string noisy = dir.path + "/noisy.csv", exact = dir.path + "/exact.csv";
  writeNoisyCastleAhrs(truth, 1.0, noisy);
  test::writeCastleAhrs(truth, truth.size(), exact);

  const TrackRun streamed = trackCastle(dir, " --ahrs " + noisy);
  const std::vector<std::string> streamed_rows = rowsWithoutTime(dir.path + "/track.csv");
  const TrackRun preloaded = trackCastle(dir, " --ahrs " + noisy + " --preload");
  INFO(streamed.output);
  CHECK(rowsWithoutTime(dir.path + "/track.csv") == streamed_rows);  // every status and pose digit
  // The noisy log leaves frames predicted (session 11: tracked 1, predicted 4), and both runs say why.
  CHECK(countStatus(streamed.rows, "predicted") >= 1);
  CHECK(streamed.output.find(kWarning) != std::string::npos);
  CHECK(streamed.output.find("ekf.attitude_increment_window = 30") != std::string::npos);
  CHECK(preloaded.output.find(kWarning) != std::string::npos);

  // The same frames with the exact attitude: all tracked, streamed, and no warning.
  const TrackRun clean = trackCastle(dir, " --ahrs " + exact);
  INFO(clean.output);
  CHECK(countStatus(clean.rows, "tracked") == kFrames);
  CHECK(clean.output.find(kWarning) == std::string::npos);

  // What the warning advises: the increments weighed by their measured noise track more frames,
  // and the warning, now answered, is not repeated.
  { std::ofstream(dir.path + "/window.cfg") << "ekf.attitude_increment_window = 30\n"; }
  const TrackRun weighed = trackCastle(dir, " --ahrs " + noisy + " --config " + dir.path + "/window.cfg");
  INFO(weighed.output);
  CHECK(countStatus(weighed.rows, "tracked") > countStatus(streamed.rows, "tracked"));
  CHECK(weighed.output.find(kWarning) == std::string::npos);
}

}  // namespace mapfix
