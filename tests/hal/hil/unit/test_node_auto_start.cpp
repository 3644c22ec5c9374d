// mapfix-node's pose.init auto: the localizer starts the tracker with no initial pose and
// restarts it after a loss (frames blanked), on ViSP's Castle-simu frames (the scene the
// localizer locates today, docs/LOCALIZATION.md), with roll and pitch from the autopilot's
// attitude; no ODOMETRY before the start or while lost; no heap allocation while tracking.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "castle_locate_db.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix_test.hpp"
#include "node.hpp"
#include "node_setup.hpp"
#include "tracker_source.hpp"

using namespace mapfix;
using namespace mapfix::node;

namespace {

struct Run {
  int poses_before_start = 0, poses_while_blank = 0, relocalized_poses = 0, first_pose = -1;
  int lost_at = -1, restarted_at = -1, bad_quality = 0, worst_frame = -1, poses_settling = 0;
  double max_centre_m = 0, max_rot_deg = 0, worst_sigma_m = 0;
  std::size_t tracking_allocs = 0, tracking_frames = 0, other_allocs = 0;
};
}  // namespace

TEST_CASE("pose.init auto: the localizer starts the tracker and restarts it after a forced loss") {
  const std::string db_path = castleDbFile();
  if (db_path.empty()) return;
  std::string error;
  std::vector<io::TrajectoryRow> truth;
  REQUIRE_MESSAGE(io::readTrajectoryCsv(MAPFIX_CASTLE_GT, &truth, &error), error);
  std::vector<io::GreyImage> images(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    char path[64];
    std::snprintf(path, sizeof path, "/Images/Image_%04d.pgm", int(truth[i].frame));
    REQUIRE_MESSAGE(io::readGrey(kCastle + path, &images[i], &error), error);
  }
  NodeConfig cfg;
  cfg.model_up = "+y";
  cfg.sim.model_files = {kCastle + "/Models/chateau.cao"};  // the tracker's model (cube.cao is clutter to it)
  cfg.sim.trajectory_file = MAPFIX_CASTLE_GT;
  cfg.pose_init = "auto";
  cfg.database_file = db_path;
  cfg.locate_budget_given = true;  // no time budget: the frames are fed by hand, not in real time
  NodeParts parts;
  REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
  ::unlink(db_path.c_str());
  auto* source = dynamic_cast<TrackerPoseSource*>(parts.poses.get());
  REQUIRE(source != nullptr);
  CHECK(std::string(source->state()) == "tracker: locating (no pose yet)");
  REQUIRE(source->autoStart() != nullptr);
  CHECK(source->autoStart()->options().locate.localizer.min_inliers == 5u);
  CHECK(source->autoStart()->options().locate.localizer.time_budget_ms == 0.0);

  // The data set's 40 frames forward, back and forward again; frames 60-99 blanked (lens cap,
  // a dark tunnel), which the tracker must report as lost before the localizer takes over again.
  const int n = 160, blank_first = 60, blank_last = 99;
  std::vector<std::uint8_t> blank(640 * 480, 90);
  io::SimAhrs ahrs(7, 30.0, 0.5, 40.0);  // an autopilot's attitude: 0.5 degrees of slow error, any heading
  Run run;
  int last_start = -1;
  for (int k = 0; k < n; ++k) {
    const int cycle = k % 78, index = cycle < 40 ? cycle : 78 - cycle;  // 0..39..1
    const bool blanked = k >= blank_first && k <= blank_last;
    FrameSlot slot;
    slot.luma = ImageU8(blanked ? blank.data() : const_cast<std::uint8_t*>(images[std::size_t(index)].pixels.data()),
                        640, 480);
    slot.sequence = std::uint64_t(k);
    slot.t_capture_ns = slot.t_frame_ns = 1000000000 + std::int64_t(k) * 33333333;
    const Pose& true_pose = truth[std::size_t(index)].camera_T_model;
    const AutopilotState ap =
        autopilotAttitude(ahrs.next(true_pose.rotation, UpAxis::kPosY), parts.frames, slot.t_capture_ns);
    const bool was_tracking = std::string(source->state()) == "tracker: tracking";
    PoseEstimate est;
    const std::size_t before = test::threadAllocationCount();
    const int r = source->process(slot, ap, &est);
    const std::size_t allocs = test::threadAllocationCount() - before;
    REQUIRE(r >= 0);
    if (was_tracking && std::string(source->state()) == "tracker: tracking" && k > run.first_pose + 5) {
      run.tracking_allocs += allocs;
      ++run.tracking_frames;
    } else {
      run.other_allocs += allocs;  // locating, the starts, predicted frames: asserted too
    }
    if (blanked && run.lost_at < 0 && source->last().status == TrackStatus::kLost) run.lost_at = k;
    if (r != 1) continue;
    if (run.first_pose < 0) run.first_pose = k, last_start = k;
    run.poses_while_blank += blanked;
    if (est.relocalized) {
      ++run.relocalized_poses;
      if (run.restarted_at < 0) run.restarted_at = k;
      last_start = k;
    }
    run.poses_settling += k > last_start && k <= last_start + 3;
    run.bad_quality += est.quality < 1 || est.quality > 100;
    if (blanked) continue;
    const double centre_m = (est.camera_T_model.originOfInverse() - true_pose.originOfInverse()).norm();
    if (centre_m > run.max_centre_m) {
      run.max_centre_m = centre_m, run.worst_frame = k;
      // What the autopilot is told about it: the position sigma it sends (covariance x, y, z).
      run.worst_sigma_m = std::sqrt(double(est.covariance[0] + est.covariance[6] + est.covariance[11]));
    }
    run.max_rot_deg = std::max(run.max_rot_deg, logSO3(est.camera_T_model.rotation * true_pose.rotation.transpose()).norm() * 180 / M_PI);
  }
  const PoseSourceStats st = source->stats();
  MESSAGE("first pose at frame " << run.first_pose << ", lost at " << run.lost_at << ", restarted at " << run.restarted_at
                                 << "; localizer " << st.located << "/" << st.locate_attempts << " located, " << st.starts
                                 << " starts, max " << st.locate_ms_max << " ms; max error " << run.max_centre_m << " m (frame " << run.worst_frame << ", sent sigma " << run.worst_sigma_m << " m), "
                                 << run.max_rot_deg << " deg; "
                                 << run.tracking_allocs << " allocations in " << run.tracking_frames
                                 << " tracking frames, " << run.other_allocs << " in the other frames; last refusal: "
                                 << std::string(source->lastLocateReason()));
  CHECK(run.first_pose >= 0);
  CHECK(run.first_pose < 20);
  CHECK(run.relocalized_poses == 1);  // the first start is not a reset; the restart is, once
  CHECK(run.lost_at >= blank_first);
  CHECK(run.poses_while_blank == 0);
  CHECK(run.restarted_at > blank_last);
  CHECK(run.restarted_at < blank_last + 30);
  CHECK(st.starts == 2);
  CHECK(run.bad_quality == 0);
  // The localizer's start criterion on Castle-simu (2 cm, 2 degrees); the attitude's 0.5 degrees
  // of slow error reaches the tracker's rotation (runs: 0.4-1.0 degrees, 4-11 mm: the tracker's
  // hypothesis search has a time budget, so a loaded machine changes its result). The tracker's
  // restart transient (frame 101 after the restart at 100: 21.9 mm, sent with sigma 1.1 mm) is not
  // sent: no pose in the 3 frames after a localizer start (TrackerPoseSource::kSettleFrames).
  CHECK(run.poses_settling == 0);
  CHECK(run.max_centre_m < 0.02);
  CHECK(run.max_rot_deg < 2.0);
  CHECK(run.tracking_frames > 40);
  // Nothing on the heap after init: not while locating, not at the starts, not while tracking.
  CHECK(run.tracking_allocs == 0);
  CHECK(run.other_allocs == 0);
}

TEST_CASE("pose.init auto: configuration keys and errors") {
  NodeConfig cfg;
  std::string error;
  const char* no_db[] = {"mapfix-node", "--init", "auto"};
  bool help = false;
  CHECK_FALSE(parseCommandLine(3, const_cast<char**>(no_db), &cfg, &error, &help));
  CHECK(error.find("pose.db") != std::string::npos);
  NodeConfig bad;
  const char* typo[] = {"mapfix-node", "--init", "automatic", "--db", "x.mfxdb"};
  CHECK_FALSE(parseCommandLine(5, const_cast<char**>(typo), &bad, &error, &help));
  CHECK(error.find("pose.init") != std::string::npos);
  NodeConfig missing;
  missing.pose_init = "auto";
  missing.database_file = "/nonexistent/castle.mfxdb";
  NodeParts parts;
  CHECK_FALSE(makeNodeParts(missing, &parts, &error));
  CHECK(error.find("pose.db /nonexistent/castle.mfxdb") != std::string::npos);
}

TEST_CASE("pose.locate: the localizer's options, their defaults and their errors") {
  // Defaults: the library's, but the Castle eval's 5 lines and 1 m verification radius (stricter).
  const io::AutoStartOptions defaults;
  CHECK(defaults.locate.localizer.min_inliers == 5u);
  CHECK(defaults.locate.localizer.verify_radius_m == 1.0);
  CHECK(defaults.locate.localizer.time_budget_ms == 0.0);
  CHECK(defaults.locate.localizer.max_rms_px == LocalizerConfig().max_rms_px);
  const std::string keys = io::describeAutoStartOptions(defaults, "pose.locate.");
  CHECK(keys.find("pose.locate.min_inliers = 5  #") != std::string::npos);
  CHECK(keys.find("pose.locate.time_budget_ms = 0  #") != std::string::npos);
  CHECK(keys.find("pose.locate.rival_rms_ratio = 0  #") != std::string::npos);
  CHECK(keys.find("pose.locate.cap_adds_best_bases = 0  #") != std::string::npos);
  CHECK(keys.find("pose.locate.max_position_std_m = 0.5  #") != std::string::npos);
  // The JSON section and --locate set them; the command line wins.
  const std::string path = "/tmp/mapfix_node_locate_cfg.json";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs("{ \"pose\": { \"locate\": { \"min_inliers\": 6, \"verify_radius_m\": 2.5 } } }", f);
    std::fclose(f);
  }
  NodeConfig cfg;
  std::string error;
  bool help = false;
  const char* args[] = {"mapfix-node", "--config", path.c_str(), "--locate", "min_inliers=7", "--locate", "time_budget_ms=12"};
  REQUIRE_MESSAGE(parseCommandLine(7, const_cast<char**>(args), &cfg, &error, &help), error);
  CHECK(cfg.locate.locate.localizer.min_inliers == 7u);
  CHECK(cfg.locate.locate.localizer.verify_radius_m == 2.5);
  CHECK(cfg.locate.locate.localizer.time_budget_ms == 12.0);
  CHECK(cfg.locate_budget_given);
  CHECK(localizerOptions(cfg).locate.localizer.time_budget_ms == 12.0);
  // The opt-ins: the rival check, the capped vote's best bases (a flag, 0 or 1), the position test.
  NodeConfig opt;
  const char* opt_args[] = {"mapfix-node", "--locate", "rival_rms_ratio=1.5", "--locate", "cap_adds_best_bases=1",
                            "--locate", "position_map_sigma_m=0.02", "--locate", "rival_min_control_points=10"};
  REQUIRE_MESSAGE(parseCommandLine(9, const_cast<char**>(opt_args), &opt, &error, &help), error);
  CHECK(opt.locate.locate.localizer.rival_rms_ratio == 1.5);
  CHECK(opt.locate.locate.localizer.cap_adds_best_bases);
  CHECK(opt.locate.locate.localizer.position_map_sigma_m == 0.02);
  CHECK(opt.locate.locate.localizer.rival_min_control_points == 10u);
  // No budget given: half the frame period of a paced camera, none for a replay at fps 0.
  NodeConfig paced;
  paced.capture.fps = 30;
  CHECK(localizerOptions(paced).locate.localizer.time_budget_ms == doctest::Approx(500.0 / 30.0));
  paced.capture.fps = 0;
  CHECK(localizerOptions(paced).locate.localizer.time_budget_ms == 0.0);
  // Bad values: out of range, not whole, not a number, unknown key; each error names the key.
  const char* bad_json[] = {"{ \"pose\": { \"locate\": { \"min_inliers\": 2 } } }",
                            "{ \"pose\": { \"locate\": { \"min_inliers\": 5.5 } } }",
                            "{ \"pose\": { \"locate\": { \"verify_radius_m\": \"far\" } } }",
                            "{ \"pose\": { \"locate\": { \"min_lines\": 5 } } }",
                            "{ \"pose\": { \"locate\": { \"verify_radius_m\": -2 } } }",
                            "{ \"pose\": { \"locate\": { \"cap_adds_best_bases\": 2 } } }",
                            "{ \"pose\": { \"locate\": { \"max_position_std_m\": -1 } } }"};
  const char* named[] = {"pose.locate.min_inliers 2: want a whole number in [3, 256]",
                         "pose.locate.min_inliers 5.5: want a whole number", "pose.locate.verify_radius_m must be a number",
                         "pose.locate.min_lines: not a localizer key (min_inliers,", "pose.locate.verify_radius_m -2: want",
                         "pose.locate.cap_adds_best_bases 2: want 0 or 1",
                         "pose.locate.max_position_std_m -1: want a number in [0, 1000]"};
  for (int i = 0; i < 7; ++i) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs(bad_json[i], f);
    std::fclose(f);
    NodeConfig c;
    CHECK_FALSE(loadConfigFile(path, &c, &error));
    CHECK_MESSAGE(error.find(named[i]) != std::string::npos, error);
  }
  ::unlink(path.c_str());
  NodeConfig c;
  const char* bad_cli[] = {"mapfix-node", "--locate", "min_inliers"};
  CHECK_FALSE(parseCommandLine(3, const_cast<char**>(bad_cli), &c, &error, &help));
  CHECK(error.find("want KEY=NUMBER") != std::string::npos);
  const char* bad_key[] = {"mapfix-node", "--locate", "speed=3"};
  CHECK_FALSE(parseCommandLine(3, const_cast<char**>(bad_key), &c, &error, &help));
  CHECK(error.find("--locate speed: not a localizer key") != std::string::npos);
}

namespace {
// Per frame on the processing thread: poses, resets, and the heap allocations of each frame that
// was tracked after a tracked frame (the steady state); the capture thread's from frame 10 on.
class AutoStartProbe final : public NodeProbe {
 public:
  explicit AutoStartProbe(const PoseSource* source) : source_(source) {}
  void captured(std::uint64_t n) override {
    if (n == 10) capture_first_ = test::threadAllocationCount();
    if (n >= 10) capture_last_ = test::threadAllocationCount();
  }
  void processed(std::uint64_t n, const PoseEstimate* sent) override {
    const std::size_t now = test::threadAllocationCount();
    const bool tracking = std::strcmp(source_->state(), "tracker: tracking") == 0;  // no std::string: it allocates
    if (tracking && was_tracking_) steady_allocs_ += now - last_count_, ++steady_frames_;
    if (n >= 2) all_allocs_ += now - last_count_;  // every frame after the first: locates, restarts, link, health
    if (sent != nullptr) {
      ++poses_;
      if (first_pose_ == 0) first_pose_ = n;
      if (sent->relocalized) ++relocalized_, restarted_at_ = n;
      if (n > 61 && n <= 100) ++poses_while_blank_;  // processed count n = frame n - 1
    }
    was_tracking_ = tracking;
    last_count_ = now;
  }
  const PoseSource* source_;
  std::size_t capture_first_ = 0, capture_last_ = 0, steady_allocs_ = 0, all_allocs_ = 0, last_count_ = 0;
  std::uint64_t steady_frames_ = 0, poses_ = 0, first_pose_ = 0, relocalized_ = 0, restarted_at_ = 0, poses_while_blank_ = 0;
  bool was_tracking_ = false;
};
}  // namespace

TEST_CASE("pose.init auto: the node with the simulator camera starts by itself and restarts after a covered lens") {
  const std::string db_path = castleDbFile();
  if (db_path.empty()) return;
  std::string error;
  // Castle-simu as the data set has it (chateau and the placed cube) rendered along its
  // trajectory, forward and back; frames 60-99 grey (a covered lens). Gravity: the simulator's AHRS.
  NodeConfig cfg;
  cfg.model_up = "+y";
  cfg.sim.model_files = {kCastle + "/Models/chateau.cao", kCastle + "/Models/cube.cao"};
  const std::string gt = MAPFIX_CASTLE_GT;
  cfg.sim.model_places = {"", gt.substr(0, gt.rfind('/')) + "/cube_placement.txt"};
  cfg.sim.trajectory_file = gt;
  cfg.sim.frames = 160;
  cfg.sim.blank_first = 60, cfg.sim.blank_last = 99;
  cfg.pose_init = "auto";
  cfg.database_file = db_path;
  cfg.capture.fps = 0;         // as fast as the pipeline goes
  cfg.drop_when_full = false;  // every frame is processed
  cfg.capture_cpu = cfg.process_cpu = -1;
  NodeParts parts;
  REQUIRE_MESSAGE(makeNodeParts(cfg, &parts, &error), error);
  ::unlink(db_path.c_str());
  const PoseSource* source = parts.poses.get();
  std::atomic<bool> stop{false};
  Node node(cfg, std::move(parts.camera), std::move(parts.poses), parts.frames, &stop);
  AutoStartProbe probe(source);
  node.setProbe(&probe);
  REQUIRE(node.run() == 0);
  const NodeCounters c = node.counters();
  const PoseSourceStats st = source->stats();
  MESSAGE("first pose after " << probe.first_pose_ << " frames, restarted at frame " << probe.restarted_at_ - 1 << ", "
                              << probe.poses_ << " poses of " << c.processed << "; localizer " << st.located << "/"
                              << st.locate_attempts << ", " << st.starts << " starts, max " << st.locate_ms_max
                              << " ms; allocations: " << probe.steady_allocs_ << " in " << probe.steady_frames_
                              << " tracked frames after tracked frames, " << probe.all_allocs_
                              << " in all frames after the first, capture thread " << probe.capture_last_ - probe.capture_first_
                              << "; dropped " << c.dropped << ", camera " << c.camera_dropped << ", while locating "
                              << c.locate_dropped);
  CHECK(c.processed == 160);
  CHECK(c.dropped == 0);
  CHECK(probe.first_pose_ >= 1);
  CHECK(probe.first_pose_ <= 20);
  CHECK(probe.poses_while_blank_ == 0);
  CHECK(probe.relocalized_ == 1);
  CHECK(probe.restarted_at_ > 100);
  CHECK(c.reset_counter == 1);
  CHECK(st.starts == 2);
  CHECK(probe.poses_ >= 80);
  CHECK(probe.steady_frames_ >= 60);
  CHECK(probe.steady_allocs_ == 0);
  CHECK(probe.all_allocs_ == 0);
  CHECK(probe.capture_last_ - probe.capture_first_ == 0);
}
