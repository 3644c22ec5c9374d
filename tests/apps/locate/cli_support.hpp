#pragma once
// What the end-to-end localization tests share: the programs next to the test executable, a
// temporary directory, running a command, Castle-simu's AHRS and pose rows.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "temp_dir.hpp"

namespace mapfix::test {

inline std::string exe(const std::string& name) {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string self(buf, std::size_t(n > 0 ? n : 0));
  return self.substr(0, self.rfind('/')) + "/" + name;
}


// Runs `command` with stderr folded into *output; the exit code, or -1.
inline int run(const std::string& command, std::string* output) {
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) *output += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline const std::string& castleDir() {
  static const std::string dir = vispData("mbt-depth/Castle-simu");
  return dir;
}

// The models and placement both programs take for Castle-simu.
inline std::string castleModelArgs() {
  return " --model " + castleDir() + "/Models/chateau.cao --model " + castleDir() +
         "/Models/cube.cao --place " + testData("castle_simu/cube_placement.txt") +
         " --up +y --intrinsics 700,700,320,240";
}

// Castle-simu's camera (640x480, f 700) and its frame `frame` (1-based) as the programs read them.
inline Intrinsics castleIntrinsics() {
  Intrinsics k;
  std::string error;
  (void)io::parseIntrinsics("700,700,320,240", &k, &error);
  k.width = 640;
  k.height = 480;
  return k;
}

inline bool readCastleFrame(int frame, io::GreyImage* image, std::string* error) {
  char name[32];
  std::snprintf(name, sizeof name, "/Images/Image_%04d.pgm", frame);
  return io::readGrey(castleDir() + name, image, error);
}

// An AHRS file (the tracker issue's CSV) for the first `frames` rows of the truth: exact roll and
// pitch, yaw off by 40 degrees (the localizer uses no yaw of a single frame).
inline void writeCastleAhrs(const std::vector<io::TrajectoryRow>& truth, std::size_t frames,
                            const std::string& path) {
  std::ofstream ahrs(path);
  ahrs << "frame,roll_deg,pitch_deg,yaw_deg\n";
  constexpr double kDeg = 57.29577951308232;
  for (std::size_t i = 0; i < frames && i < truth.size(); ++i) {
    const RollPitchYaw a = ahrsFromCameraRModel(truth[i].camera_T_model.rotation, UpAxis::kPosY);
    ahrs << truth[i].frame << "," << a.roll_rad * kDeg << "," << a.pitch_rad * kDeg << ","
         << a.yaw_rad * kDeg + 40.0 << "\n";
  }
}

// One CSV row of mapfix-locate or mapfix-track: frame, status, then the 3x4 camera_T_model.
// has_pose: the row's status is one that carries a pose and its 12 numbers were read. Every row
// has the 12 columns, but an `init` row (mapfix-track before its first pose) and a `rejected` one
// (mapfix-locate) write the identity there: read as a pose, an init row's identity was once taken
// for a start 0.61 m off (docs/LOCALIZATION.md section 7, "Session 10 (chance pose)").
struct PoseRow {
  int frame = 0;
  std::string status;
  Pose camera_T_model;
  bool has_pose = false;
};

// The statuses whose matrix is an estimate: mapfix-track's tracked, predicted and lost (the
// filter's, however uncertain), mapfix-locate's located. Any other (init, rejected, unknown): none.
inline bool statusHasPose(const std::string& status) {
  return status == "tracked" || status == "predicted" || status == "lost" || status == "located";
}

inline std::vector<PoseRow> readPoseRows(const std::string& csv) {
  std::vector<PoseRow> rows;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    PoseRow row;
    std::getline(ss, cell, ',');
    row.frame = std::atoi(cell.c_str());
    std::getline(ss, row.status, ',');
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    int read = 0;
    for (; read < 12 && std::getline(ss, cell, ','); ++read) {
      if (cell.empty()) break;
      m(read / 4, read % 4) = std::atof(cell.c_str());
    }
    row.has_pose = read == 12 && statusHasPose(row.status);
    if (row.has_pose) row.camera_T_model = Pose::fromMatrix(m);
    rows.push_back(row);
  }
  return rows;
}

// The CSV's rows without the two time columns (features_ms, locate_ms: the machine's), which
// everything else must match.
inline std::vector<std::string> rowsWithoutTimes(const std::string& csv) {
  std::vector<std::string> rows;
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    // Columns 21 and 22 (0-based) are features_ms, locate_ms; the reason (column 15) is quoted
    // and holds no comma.
    std::string kept;
    std::size_t column = 0, start = 0;
    for (std::size_t end = 0; end != std::string::npos; start = end + 1, ++column) {
      end = line.find(',', start);
      if (column != 21 && column != 22)
        kept += line.substr(start, end == std::string::npos ? end : end - start) + ",";
    }
    rows.push_back(kept);
  }
  return rows;
}

// Castle-simu's frames 18-21 (the tower, whose sides only a compass tells apart): a 640x480
// database in dir/castle.mfxdb, AHRS rows of frames 1-21, and the mapfix-locate command that
// writes dir/located.csv (add --heading-window and more). False when mapfix-db fails (*output says).
struct CastleTower {
  std::string db, csv, locate;
  std::vector<io::TrajectoryRow> truth;
};

inline bool castleTower(const std::string& dir, CastleTower* tower, std::string* output,
                        const std::string& db_flags = "") {
  tower->db = dir + "/castle.mfxdb";
  tower->csv = dir + "/located.csv";
  if (run(exe("mapfix-db") + castleModelArgs() + db_flags + " --size 640x480 --quiet --out " + tower->db,
          output) != 0)
    return false;
  if (!io::readTrajectoryCsv(testData("castle_simu/gt.csv"), &tower->truth, output)) return false;
  writeCastleAhrs(tower->truth, 21, dir + "/ahrs.csv");
  tower->locate = exe("mapfix-locate") + " --db " + tower->db + " --intrinsics 700,700,320,240 --frames " +
                  castleDir() + "/Images/Image_%04d.pgm --first 18 --last 21 --ahrs " + dir +
                  "/ahrs.csv --verify-radius 1 --min-lines 5 --out " + tower->csv;
  return true;
}

}  // namespace mapfix::test
