// A mapfix-track --init auto run that crosses tiles (issue 7): Castle-simu in 0.25 m tiles, played
// backwards from frame 26 to 1 so that it starts in a tile that locates frame 26 but none of
// frames 1-16, covered lens over frames 14-6 (the tracker is lost), and re-localized at frame 5
// from the tile around its last tracked position, which AutoStart::moveTo loads. The control run
// shows that the start's tile alone locates none of the frames after the cover: without the move
// the tracker would stay lost.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../locate/cli_support.hpp"

namespace mapfix {
namespace {

constexpr int kFirst = 26, kBlankFrom = 14, kBlankTo = 6;  // data set frames, in play order

// Play order k = 1.. shows data set frame kFirst + 1 - k (a blank where the lens is covered), with
// its AHRS (exact roll and pitch, yaw off by 40 degrees).
void writeBackwardRun(const std::vector<io::TrajectoryRow>& truth, const std::string& dir) {
  std::ofstream ahrs(dir + "/ahrs.csv");
  ahrs << "frame,roll_deg,pitch_deg,yaw_deg\n";
  constexpr double kDeg = 57.29577951308232;
  for (int k = 1; k <= kFirst; ++k) {
    const int frame = kFirst + 1 - k;
    char name[32], source[32];
    std::snprintf(name, sizeof name, "/Image_%04d.pgm", k);
    std::snprintf(source, sizeof source, "/Image_%04d.pgm", frame);
    if (frame <= kBlankFrom && frame >= kBlankTo) {
      std::ofstream(dir + name, std::ios::binary) << "P5\n640 480\n255\n" << std::string(640 * 480, char(64));
    } else {
      std::filesystem::create_symlink(test::castleDir() + "/Images" + source, dir + name);
    }
    const RollPitchYaw a = ahrsFromCameraRModel(truth[std::size_t(frame - 1)].camera_T_model.rotation, UpAxis::kPosY);
    ahrs << k << "," << a.roll_rad * kDeg << "," << a.pitch_rad * kDeg << "," << a.yaw_rad * kDeg + 40.0 << "\n";
  }
}

}  // namespace

TEST_CASE("mapfix-track --init auto crossing tiles: a lost tracker is re-localized from the tiles around it") {
  REQUIRE_MESSAGE(::access(test::exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-track first");
  test::TempDir dir;
  std::string out, error;
  const std::string tiles = dir.path + "/castle";
  // One 0.25 m tile (n-2 e-2) holds a viewpoint but no view with enough lines: mapfix-db leaves it
  // out, says so, and writes the others.
  const int rc = test::run(test::exe("mapfix-db") + test::castleModelArgs() +
                               " --size 640x480 --quiet --tile-size 0.25 --out " + tiles,
                           &out);
  INFO(out);
  CHECK(rc == 0);
  CHECK(out.find("castle_n-2_e-2.mfxdb: not written: no view of the model shows enough vertical lines") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(tiles + "_n-2_e-2.mfxdb"));
  for (const char* tile : {"_n-2_e1.mfxdb", "_n-1_e1.mfxdb"}) REQUIRE(std::filesystem::exists(tiles + tile));
  std::vector<io::TrajectoryRow> truth;
  REQUIRE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &truth, &error));
  writeBackwardRun(truth, dir.path);
  {
    std::ofstream config(dir.path + "/lose.cfg");
    config << "ekf.lost_position_std_m = 0.05\n";  // lost within the cover (not carried through it)
  }
  // The estimate: frame 26's camera, 1 cm radius: its tile n-2 e1 alone (n-2 e0 has no file).
  const Eigen::Vector3d p = levelRModel(UpAxis::kPosY) * truth[kFirst - 1].camera_T_model.originOfInverse();
  const std::string track = test::exe("mapfix-track") + test::castleModelArgs() + " --frames " + dir.path +
                            "/Image_%04d.pgm --init auto --db " + tiles + " --near " + std::to_string(p.x()) + "," +
                            std::to_string(p.y()) + ",0.01 --ahrs " + dir.path + "/ahrs.csv --config " + dir.path +
                            "/lose.cfg --quiet --out " + dir.path + "/track.csv --last " + std::to_string(kFirst);
  out.clear();
  REQUIRE(test::run(track + " --first 1", &out) == 0);
  INFO(out);
  CHECK(out.find("1 tile of 0.25 m loaded") != std::string::npos);
  CHECK(out.find("loaded  " + tiles + "_n-2_e1.mfxdb") != std::string::npos);
  CHECK(out.find("tile reloads without allocation: buffers for up to 2 x 2 tiles") != std::string::npos);
  // Lost under the cover at about frame 15's position: its tile comes in.
  const std::size_t moved = out.find("lost near ");
  REQUIRE(moved != std::string::npos);
  CHECK(out.find("loaded  " + tiles + "_n-1_e1.mfxdb", moved) != std::string::npos);
  CHECK(out.find("2 located, 2 (re)starts") != std::string::npos);
  const std::vector<test::PoseRow> rows = test::readPoseRows(dir.path + "/track.csv");
  REQUIRE(rows.size() == std::size_t(kFirst));
  CHECK(rows.front().status == "tracked");
  const int restart_k = kFirst + 1 - (kBlankTo - 1);  // frame 5, the first after the cover
  bool lost = false;
  for (const test::PoseRow& r : rows) {
    const int frame = kFirst + 1 - r.frame;
    INFO("frame " << frame << " (play order " << r.frame << "): " << r.status);
    lost = lost || r.status == "lost";
    if (r.frame < restart_k) continue;
    CHECK(r.status == "tracked");  // from the re-localization to the end
    REQUIRE(r.has_pose);
    CHECK(positionError(r.camera_T_model, truth[std::size_t(frame - 1)].camera_T_model) < 0.02);
  }
  CHECK(lost);  // the cover lost the track: the restart was the localizer's

  // Control: the start's tile alone locates none of the frames after the cover.
  out.clear();
  REQUIRE(test::run(track + " --first " + std::to_string(restart_k), &out) == 0);
  CHECK(out.find("frames sent to the localizer, 0 located") != std::string::npos);
}

}  // namespace mapfix
