// The outline tests of a single frame (docs/LOCALIZATION.md section 7 "Castle-simu", session 14):
// LocalizerConfig::min_pose_edge_share refuses a pose whose visible model outline the image's edges
// mostly lack (Castle-simu's frame 25 under draw 3's AHRS, located 2.4 cm / 3.4 deg off by default:
// its vertical lines fit, its roof and wall horizontals miss their edges); outline_rival_ratio
// refuses a pose whose runner-up shows more of its outline (frame 23 under draw 26's AHRS: the
// tower turned by 90 degrees, 0.52 m off, outvotes the true pose by lines). A right pose (frame 9,
// exact AHRS) keeps its pose bit for bit under both. located_climb_max_turn_rad refuses a pose its
// climb onto the image's edges turns past the limit (frame 29 under draw 160, 2.1 deg off).
// orbit_rival_ratio refuses a pose whose orbit about its matched lines, climbed, shows as much of
// the image's edges (frame 29 under draw 5: the tower turned by 180 degrees, 0.73 m off). No
// allocation.
#include <string>
#include <vector>

#include "castle_query.hpp"
#include "located_run.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

// An AHRS draw's error for one frame: the eval's --ahrs-out of that seed minus --noise-deg 0 (deg).
RollPitchYaw drawError(double roll_deg, double pitch_deg, double yaw_deg) {
  RollPitchYaw e;
  e.roll_rad = roll_deg * kDeg, e.pitch_rad = pitch_deg * kDeg, e.yaw_rad = yaw_deg * kDeg;
  return e;
}

struct Runs {
  test::LocatedRun plain, checked;
};

// The frame located with the model attached, without and with `set` applied to the configuration.
template <typename Set>
Runs locateBoth(int frame, const RollPitchYaw& draw, Set set) {
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(frame, true, &error, draw), error);
  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  Runs runs;
  runs.plain = test::locateOnce(castle.db.db, castle.locator.query(), config);
  set(&config);
  runs.checked = test::locateOnce(castle.db.db, castle.locator.query(), config);
  const Pose& truth = castle.row.camera_T_model;
  MESSAGE("frame " << frame << " default: " << std::string(runs.plain.result.reason) << ", "
                   << positionError(runs.plain.result.camera_T_model, truth) << " m, "
                   << rotationErrorRad(runs.plain.result.camera_T_model, truth) / kDeg
                   << " deg; checked: " << std::string(runs.checked.result.reason) << ", outline share "
                   << runs.checked.result.pose_edge_support.share() << ", best hits "
                   << runs.checked.result.edge_support.hits << ", rival hits "
                   << runs.checked.result.runner_up_edge_support.hits);
  CHECK(runs.plain.allocations == 0);
  CHECK(runs.checked.allocations == 0);
  return runs;
}

// The two outline tests at their measured settings (session 14), and with the climb at its
// measured step (session 15).
void outlineTests(LocalizerConfig* c) {
  c->min_pose_edge_share = 0.5;
  c->outline_rival_ratio = 1.0;
}
void outlineTestsClimbing(LocalizerConfig* c) {
  outlineTests(c);
  c->outline_climb_step_rad = 0.5 * kDeg;
}

bool wrong(const test::LocatedRun& run, const Pose& truth) {
  return ok(run.result.status) && !test::castleRight(run.result, truth);
}

const Pose& truthOf(int frame) {
  static std::vector<io::TrajectoryRow> rows;
  std::string error;
  if (rows.empty())
    REQUIRE_MESSAGE(io::readTrajectoryCsv(test::testData("castle_simu/gt.csv"), &rows, &error), error);
  return rows.at(std::size_t(frame - 1)).camera_T_model;
}

// Passes the image's answers through and keeps the poses it was asked about.
class RecordingSupport : public PoseImageSupport {
 public:
  explicit RecordingSupport(PoseImageSupport* image) : image_(image) {}
  bool support(const Pose& camera_T_model, EdgeSupportScore* score) override {
    if (asked.size() < asked.capacity()) asked.push_back(camera_T_model);
    return image_->support(camera_T_model, score);
  }
  std::vector<Pose> asked;

 private:
  PoseImageSupport* image_;
};

std::size_t posesAskedTwice(const std::vector<Pose>& asked) {
  std::size_t twice = 0;
  for (std::size_t i = 0; i < asked.size(); ++i)
    for (std::size_t j = i + 1; j < asked.size(); ++j) twice += samePose(asked[i], asked[j]) ? 1u : 0u;
  return twice;
}

}  // namespace

TEST_CASE("min_pose_edge_share: a near-wrong pose whose horizontals miss the image's edges is refused") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  const Runs runs = locateBoth(25, drawError(-1.611296, 0.058691, 0.809235),
                               [](LocalizerConfig* c) { c->min_pose_edge_share = 0.5; });
  REQUIRE(wrong(runs.plain, truthOf(25)));  // the premise: a confident near-wrong pose by default
  CHECK(runs.plain.result.pose_edge_support.segments == 0);  // not asked
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "the image shows too little of the pose's outline");
  CHECK(runs.checked.result.pose_edge_support.segments > 0);
  CHECK(runs.checked.result.pose_edge_support.share() < 0.45);  // 0.395 measured
}

TEST_CASE(
    "outline_rival_ratio: the tower turned by 90 degrees is refused when its rival shows more outline") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  const Runs runs = locateBoth(23, drawError(1.565926, 1.696969, -0.848924),
                               [](LocalizerConfig* c) { c->outline_rival_ratio = 1.0; });
  REQUIRE(wrong(runs.plain, truthOf(23)));
  CHECK(positionError(runs.plain.result.camera_T_model, truthOf(23)) > 0.3);  // 0.52 m, 89 deg
  // Its outline alone would not refuse it: the turned tower shows most of its own.
  CHECK(runs.plain.result.runner_up > 0);
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "ambiguous: another pose fits nearly as well");
  CHECK(runs.checked.result.runner_up_edge_support.hits >= runs.checked.result.edge_support.hits);
  CHECK(runs.checked.result.edge_support.share() > 0.55);  // 0.626 measured: above a 0.5 floor
}

TEST_CASE("outline_climb_step_rad: a rival a few centimetres off its edges climbs past the turned tower") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // Frame 20 under draw 61's AHRS: the tower turned by 90 degrees outvotes the true pose (6 lines
  // to 4) and, as scored, outshines it too (877 hits to 779): the true runner-up, 3 cm off at its
  // hypothesis, sits beside its edges.
  const Runs runs = locateBoth(20, drawError(-1.798552, -1.476295, 0.603909), [](LocalizerConfig* c) {
    outlineTestsClimbing(c);
    c->outline_climb_levels = 2;
  });
  Runs unclimbed = locateBoth(20, drawError(-1.798552, -1.476295, 0.603909), outlineTests);
  REQUIRE(wrong(unclimbed.checked, truthOf(20)));  // the premise: the outline tests alone keep it
  CHECK(positionError(unclimbed.checked.result.camera_T_model, truthOf(20)) > 0.3);  // 0.54 m
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "ambiguous: another pose fits nearly as well");
  CHECK(runs.checked.result.runner_up_edge_support.hits >
        unclimbed.checked.result.runner_up_edge_support.hits);
  CHECK(runs.checked.result.runner_up_edge_support.hits >= runs.checked.result.edge_support.hits);
}

TEST_CASE(
    "outline_climb_step_rad: a rival whose yaw error is traded for a shift orbits back onto its edges") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // Frame 23 under draw 82's AHRS: the turned tower again, but the true runner-up is 6.4 deg off in
  // yaw and 4 cm aside (its few lines in place, the rest of the outline off), 0.30 of its outline
  // shown to the best's 0.64. Turns and moves alone left it short (session 15); the orbits and
  // the graded score bring it past the best (session 16).
  const RollPitchYaw draw = drawError(-2.748366, 0.014998, -0.497387);
  const Runs runs = locateBoth(23, draw, outlineTestsClimbing);
  Runs unclimbed = locateBoth(23, draw, outlineTests);
  REQUIRE(wrong(unclimbed.checked, truthOf(23)));  // the premise: the outline tests alone keep it
  CHECK(positionError(unclimbed.checked.result.camera_T_model, truthOf(23)) > 0.3);  // 0.52 m
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "ambiguous: another pose fits nearly as well");
  CHECK(runs.checked.result.runner_up_edge_support.hits >= runs.checked.result.edge_support.hits);
}

TEST_CASE("located_climb_max_turn_rad: a pose resected 2.1 deg off, whose outline climbs away, is refused") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // Frame 29 under draw 160's AHRS: 6 corners fit 2.1 deg off the truth, half of the outline shows
  // (above the 0.5 floor) and no rival reaches it. Climbed onto the image's edges, the pose turns
  // 2.8 deg (session 17).
  const Runs runs = locateBoth(29, drawError(-2.050821, -0.934820, -0.544330), [](LocalizerConfig* c) {
    outlineTestsClimbing(c);
    c->located_climb_max_turn_rad = 1.0 * kDeg;
  });
  Runs unchecked = locateBoth(29, drawError(-2.050821, -0.934820, -0.544330), outlineTestsClimbing);
  REQUIRE(wrong(unchecked.checked, truthOf(29)));  // the premise: the outline tests and climb keep it
  CHECK(rotationErrorRad(unchecked.checked.result.camera_T_model, truthOf(29)) > 2.0 * kDeg);  // 2.14
  CHECK(unchecked.checked.result.located_climb_turn_rad < 0);                                  // not asked
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) == "the image's edges turn the pose away");
  CHECK(runs.checked.result.located_climb_turn_rad > 2.0 * kDeg);  // 2.83 measured
}

TEST_CASE("located_climb_max_turn_rad: a right pose climbs less than the limit and keeps its pose") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // Frame 27 under the same draw: located 1.5 mm / 0.30 deg off.
  const Runs runs = locateBoth(27, drawError(-0.344488, 0.994899, 0.952557), [](LocalizerConfig* c) {
    c->outline_climb_step_rad = 0.5 * kDeg;
    c->located_climb_max_turn_rad = 1.0 * kDeg;
  });
  REQUIRE(ok(runs.plain.result.status));
  REQUIRE(test::castleRight(runs.plain.result, truthOf(27)));
  REQUIRE(ok(runs.checked.result.status));
  CHECK(runs.checked.result.camera_T_model.matrix() == runs.plain.result.camera_T_model.matrix());
  CHECK(runs.checked.result.located_climb_turn_rad >= 0);
  CHECK(runs.checked.result.located_climb_turn_rad <= 1.0 * kDeg);
}

// The orbit rival at its measured ratio (session 20), with the climb it compares by.
void orbitRival(LocalizerConfig* c) {
  c->outline_climb_step_rad = 0.5 * kDeg;
  c->orbit_rival_ratio = 0.8;
}

TEST_CASE(
    "orbit_rival_ratio: the tower turned by 180 deg, whose orbit about its lines shows as much, is refused") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // Frame 29 under draw 5's AHRS: 6 lines of the tower's back fit its front turned by 180 deg, and
  // no runner-up is near the truth; the defaults locate it 0.73 m off.
  const Runs runs = locateBoth(29, drawError(2.005523, -0.825887, -0.630122), orbitRival);
  REQUIRE(wrong(runs.plain, truthOf(29)));  // the premise
  CHECK(positionError(runs.plain.result.camera_T_model, truthOf(29)) > 0.5);
  CHECK_FALSE(ok(runs.checked.result.status));
  CHECK(std::string(runs.checked.result.reason) ==
        "ambiguous: the pose turned about the scene shows as much");
}

TEST_CASE("orbit_rival_ratio: a right pose's orbits show less of the image, and it keeps its pose") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  for (const int frame : {9, 27}) {
    CAPTURE(frame);
    const Runs runs = locateBoth(frame, RollPitchYaw(), orbitRival);
    REQUIRE(ok(runs.plain.result.status));
    REQUIRE(test::castleRight(runs.plain.result, truthOf(frame)));
    REQUIRE(ok(runs.checked.result.status));
    CHECK(runs.checked.result.camera_T_model.matrix() == runs.plain.result.camera_T_model.matrix());
  }
}

TEST_CASE("the outline tests keep a right pose as it was") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  // The climb climbs only a rival that reaches the best's count.
  const Runs runs = locateBoth(9, RollPitchYaw(), outlineTestsClimbing);
  REQUIRE(ok(runs.plain.result.status));
  REQUIRE(test::castleRight(runs.plain.result, truthOf(9)));
  REQUIRE(ok(runs.checked.result.status));
  CHECK(runs.checked.result.camera_T_model.matrix() == runs.plain.result.camera_T_model.matrix());
  CHECK(runs.checked.result.pose_edge_support.share() > 0.6);
  REQUIRE(runs.checked.result.runner_up > 0);  // its runner-up was weighed, and shows less
  CHECK(runs.checked.result.runner_up_edge_support.segments > 0);
  CHECK(runs.checked.result.runner_up_edge_support.hits < runs.checked.result.edge_support.hits);
}

TEST_CASE("the outline tests ask the image about each pose once") {
  if (!test::castleInstalled()) {
    MESSAGE("Castle-simu not installed (scripts/deps.sh data): skipped");
    return;
  }
  std::string error;
  test::CastleFrameQuery castle;
  REQUIRE_MESSAGE(castle.load(9, true, &error, RollPitchYaw()), error);
  LocalizerConfig config = io::FrameLocator::localizerConfig(castle.options);
  outlineTests(&config);
  LocateQuery query = castle.locator.query();
  RecordingSupport recording(query.image_support);
  recording.asked.reserve(16);  // before the run: its pushes must not allocate
  query.image_support = &recording;
  const test::LocatedRun run = test::locateOnce(castle.db.db, query, config);
  REQUIRE(ok(run.result.status));
  // The best's resected pose (the rival test's and the outline floor's), the runner-up at its
  // hypothesis and resected: three poses, each rendered once.
  CHECK(recording.asked.size() == 3);
  CHECK(posesAskedTwice(recording.asked) == 0);
  CHECK(run.result.pose_edge_support.hits == run.result.edge_support.hits);
  CHECK(run.allocations == 0);
}
