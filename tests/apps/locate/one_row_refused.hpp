#pragma once
// What the refusal-test flags of mapfix-locate (--refit-tilt, --leave-line-out) are each checked
// for: over Castle-simu's frames 1-40 under one unseen AHRS draw, the flag turns exactly one
// confident wrong frame into a rejection with its reason, and leaves every other row (decision,
// pose, counts, stds) as it was, times aside.
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace mapfix::test {

struct OneRowRefused {
  std::string ahrs;     // tests/data's AHRS log of the draw
  std::string db;       // mapfix-db's options beyond the castle's (" --facade-bins on-axes")
  std::string base;     // appended to both commands (the flag's partner options)
  std::string flag;     // appended to the command
  int frame = 0;        // located wrong by default, rejected with the flag
  std::string reason;   // the rejected row's reason
  int min_located = 0;  // the rows compared hold located frames (the count measured, less a margin)
};

inline void checkOneRowRefused(const OneRowRefused& c) {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  TempDir dir;
  std::string out;
  CastleTower tower;  // the database and the truth
  REQUIRE_MESSAGE(castleTower(dir.path, &tower, &out, c.db), out);
  const std::string locate = tower.locate + " --first 1 --last 40 --ahrs " + testData(c.ahrs) + c.base;
  out.clear();
  REQUIRE_MESSAGE(run(locate, &out) == 0, out);
  const std::vector<std::string> plain = rowsWithoutTimes(tower.csv);
  const std::vector<PoseRow> plain_rows = readPoseRows(tower.csv);
  out.clear();
  REQUIRE_MESSAGE(run(locate + " " + c.flag, &out) == 0, out);
  const std::vector<std::string> flagged = rowsWithoutTimes(tower.csv);
  const std::vector<PoseRow> flagged_rows = readPoseRows(tower.csv);
  REQUIRE(plain.size() == 41);  // the header and frames 1-40
  REQUIRE(flagged.size() == plain.size());
  REQUIRE(flagged_rows.size() == 40);

  // The premise: without the flag the frame is a confident wrong pose (not within 2 cm and 2 deg).
  const PoseRow& before = plain_rows[std::size_t(c.frame - 1)];
  REQUIRE(before.frame == c.frame);
  REQUIRE(before.has_pose);
  const Pose& truth = tower.truth[std::size_t(c.frame - 1)].camera_T_model;
  const double position_m = positionError(before.camera_T_model, truth);
  const double rotation_deg = rotationErrorRad(before.camera_T_model, truth) * 180.0 / 3.14159265358979;
  INFO("default frame " << c.frame << ": " << position_m << " m, " << rotation_deg << " deg off");
  CHECK((position_m > 0.02 || rotation_deg > 2.0));
  // With the flag, refused for its reason.
  CHECK(flagged_rows[std::size_t(c.frame - 1)].status == "rejected");
  CHECK(flagged[std::size_t(c.frame)].find(",\"" + c.reason + "\",") != std::string::npos);
  int located = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    if (i == std::size_t(c.frame)) continue;
    INFO("CSV line " << i);
    CHECK(flagged[i] == plain[i]);
    located += i > 0 && plain_rows[i - 1].status == "located";
  }
  CHECK(located >= c.min_located);
}

}  // namespace mapfix::test
