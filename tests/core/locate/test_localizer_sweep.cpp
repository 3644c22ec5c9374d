// A yaw sweep through the whole Localizer (enhanced hashing, verification, final resection) against
// a panorama database view 0.36 m from the sweep's spot: with the resection over all frames every
// frame's pose is right; session 5's one-frame P2P leaves the other frames on their AHRS tilt.
// Zero heap allocations per query either way.
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix_test.hpp"
#include "panorama_db.hpp"
#include "sweep_query.hpp"

using namespace mapfix;

namespace {

using test::PanoramaDb;

// One grid panorama at `centre` holding every edge (no occluders), sorted by azimuth, and
// `high_edges` short edges 47-52 deg above the horizon, 4 m around: above every frame of the sweep
// (half the image height is 31 deg at f = 400), and too short (0.21 in tan elevation) for the
// enhanced series, so only the verification's expected count sees them.
void buildDb(const test::SweepScene& s, const Eigen::Vector3d& centre, PanoramaDb* p, int high_edges = 0) {
  for (std::uint32_t e = 0; e < s.edges.size(); ++e)
    p->lines.push_back(test::panoramaLine(s.edges[e], e, centre));
  for (int i = 0; i < high_edges; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * (i + 0.5) / high_edges;
    const Eigen::Vector3d foot = centre + 4.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const test::SweepEdge high{foot + Eigen::Vector3d(0, 0, 4.0 * std::tan(52.0 * test::kSweepDeg)),
                               foot + Eigen::Vector3d(0, 0, 4.0 * std::tan(47.0 * test::kSweepDeg)), VlfSide(i % 2)};
    p->lines.push_back(test::panoramaLine(high, std::uint32_t(s.edges.size() + std::size_t(i)), centre));
  }
  bindPanorama(centre, p);
  p->db.up = UpAxis::kPosZ;
}

struct SweepRun {
  LocateResult result;
  test::FrameErrors errors;
  std::size_t allocations = 0;
  std::size_t posed_frames = 0;
  bool reference_posed = false;  // read here: the result's spans point into the localizer's arena
  std::vector<Matrix6d> frame_covariances;  // likewise copied
  std::vector<bool> frame_posed;              // likewise
  std::vector<double> frame_rotation_std_deg;  // each frame's, from its reported covariance
};

LocalizerConfig sweepConfig(bool all_frames) {
  LocalizerConfig config;
  config.sweep_all_frames = all_frames;
  config.max_frames = 8;
  return config;
}

// The sweep's merged lines and each frame's own (they must outlive the query that points at them).
struct SweepLines {
  FixedVector<QueryLine, 256> merged, frames;
};

LocateQuery sweepQuery(const test::SweepScene& s, bool (*cornerless)(std::uint32_t), bool with_frame_lines,
                       SweepLines* lines) {
  test::sweepQueryLines(s, &lines->merged, &lines->frames, cornerless);
  LocateQuery q;
  q.kind = ViewKind::kPanorama;
  q.lines = Span<const QueryLine>(lines->merged.data(), lines->merged.size());
  q.frames = Span<const QueryFrame>(s.frames.data(), s.frames.size());
  q.camera = s.camera;
  if (with_frame_lines) q.frame_lines = Span<const QueryLine>(lines->frames.data(), lines->frames.size());
  return q;
}

SweepRun locateSweep(const test::SweepScene& s, const PanoramaDb& p, const LocalizerConfig& config,
                     bool with_frame_lines, bool (*cornerless)(std::uint32_t) = nullptr,
                     Span<const QuerySegment> segments = Span<const QuerySegment>()) {
  test::InitializedLocalizer initialized(config, p.db);
  Localizer& localizer = initialized.localizer;
  SweepLines lines;
  LocateQuery q = sweepQuery(s, cornerless, with_frame_lines, &lines);
  q.segments = segments;
  SweepRun run;
  {
    mapfix::test::AllocationScope scope;
    const Status status = localizer.locate(q, LocateMethod::kEnhanced, &run.result);
    run.allocations = scope.count();
    REQUIRE(ok(status));
  }
  if (ok(run.result.status)) {
    run.frame_covariances.assign(run.result.frame_covariances.begin(), run.result.frame_covariances.end());
    for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
      run.frame_posed.push_back(run.result.framePosed(f));
      const Pose pose = run.result.framePose(q, f, localizer.levelRModel());
      if (f < run.frame_covariances.size())
        run.frame_rotation_std_deg.push_back(poseStdDev(pose, run.frame_covariances[f]).rotation_camera_rad.norm() /
                                             test::kSweepDeg);
      if (!run.frame_posed.back()) continue;  // sweep_unfixed_frames_unposed: that frame has no pose
      run.errors.add(pose, s.truth[f]);
      ++run.posed_frames;
    }
    run.reference_posed = run.result.framePosed(run.result.reference_frame);
  }
  // More frames than the localizer was sized for are refused, not overrun.
  std::vector<QueryFrame> many(9);
  q.frames = Span<const QueryFrame>(many.data(), many.size());
  LocateResult refused;
  CHECK(localizer.locate(q, LocateMethod::kEnhanced, &refused) == Status::kCapacityExceeded);
  return run;
}

}  // namespace

TEST_CASE("localizer: a sweep's pose from all its frames puts every frame within 1 cm / 0.3 deg") {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    CAPTURE(seed);
    // Yaw differences good to 0.3 deg, as in the rooms evaluation: the verification's one 4-DoF pose
    // for all frames (3 x 0.004 rad) does not absorb 1 deg per frame (the sweep pose does: test_sweep_pose).
    const test::SweepScene s = test::makeSweepScene(seed, 0.3);
    PanoramaDb p;
    buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
    const SweepRun all = locateSweep(s, p, sweepConfig(true), true);
    const SweepRun merged = locateSweep(s, p, sweepConfig(true), false);
    const SweepRun one = locateSweep(s, p, sweepConfig(false), true);
    LocalizerConfig level_only = sweepConfig(true);  // one 4-DoF pose, every frame on its AHRS attitude
    level_only.sweep_frame_tilt = level_only.sweep_frame_yaw = false;
    const SweepRun level = locateSweep(s, p, level_only, true);
    MESSAGE("seed " << seed << ": all frames " << std::string(all.result.reason) << " " << all.errors.position_m << " m / "
                    << all.errors.rotation_deg << " deg (rms " << all.result.rms_px << " px), merged lines only " << std::string(merged.result.reason) << " "
                    << merged.errors.position_m << " m / " << merged.errors.rotation_deg << " deg; one frame "
                    << std::string(one.result.reason) << " " << one.errors.position_m << " m / " << one.errors.rotation_deg
                    << " deg");
    REQUIRE(ok(all.result.status));
    CHECK(all.result.frame_poses.size() == s.frames.size());
    CHECK(all.result.frame_covariances.size() == s.frames.size());
    CHECK(all.errors.position_m < 0.01);
    CHECK(all.errors.rotation_deg < 0.3);
    CHECK(all.result.covariance.diagonal().minCoeff() > 0.0);
    // Without the frames' own lines some frame has no corner of its own and keeps its AHRS tilt:
    // refused, or (when every frame kept a corner pair) as good.
    const bool refused = std::string(merged.result.reason) == "a frame's attitude is not fixed by its corners";
    CHECK((refused || (ok(merged.result.status) && merged.errors.rotation_deg < 0.5)));
    // Frames kept on their AHRS attitude carry its 1-deg error in their covariance: refused.
    CHECK(std::string(level.result.reason) == "a frame's attitude is not fixed by its corners");
    // The one-frame resection is refused or leaves some frame about a degree off.
    CHECK((!ok(one.result.status) || one.errors.rotation_deg > 0.5));
    CHECK(one.result.frame_poses.empty());
    CHECK(all.allocations == 0);
    CHECK(one.allocations == 0);
  }
}

// The one-frame resection's other frames (frame_covariance.hpp): each gets its own covariance,
// holding its AHRS attitude; off, the report before (none); the decisions and poses the same.
// With sweep_level_pose_keeps_centre the level pose is at the resected frame's centre.
TEST_CASE("localizer: a one-frame sweep reports every frame's covariance (sweep_frame_covariances)") {
  int located = 0, kept_located = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed, 0.3);
    PanoramaDb p;
    buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
    const LocalizerConfig config = sweepConfig(false);
    REQUIRE(config.sweep_frame_covariances);  // the default
    LocalizerConfig reference_only = config;
    reference_only.sweep_frame_covariances = false;
    const SweepRun one = locateSweep(s, p, config, true);
    const SweepRun old = locateSweep(s, p, reference_only, true);
    LocalizerConfig keeping = config;  // sweep_level_pose_keeps_centre: the level pose at the P2P's centre
    keeping.sweep_level_pose_keeps_centre = true;
    const SweepRun kept = locateSweep(s, p, keeping, true);
    CHECK(kept.allocations == 0);
    if (ok(kept.result.status)) {
      const Pose& resected = kept.result.camera_T_model;
      const Eigen::Vector3d centre = -(resected.rotation.transpose() * resected.translation);
      CHECK((kept.result.level_pose.centreModel(levelRModel(p.db.up)) - centre).norm() < 1e-9);
      ++kept_located;
    }
    CHECK(one.allocations == 0);
    CHECK(std::string(one.result.reason) == std::string(old.result.reason));
    CHECK(one.result.camera_T_model.rotation == old.result.camera_T_model.rotation);
    CHECK(one.result.camera_T_model.translation == old.result.camera_T_model.translation);
    CHECK(one.result.covariance == old.result.covariance);
    CHECK(old.frame_covariances.empty());
    if (!ok(one.result.status)) continue;
    ++located;
    REQUIRE(one.frame_covariances.size() == s.frames.size());
    for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
      const Matrix6d& c = one.frame_covariances[f];
      if (f == one.result.reference_frame) {
        CHECK(c == one.result.covariance);
        continue;
      }
      // The frame's own AHRS tilt (1 deg per axis) and the yaw difference: more than the tilt sigma
      // about each level axis, more than the reference's std.
      const Eigen::Matrix3d level_w = s.frames[f].camera_R_level.transpose() * c.bottomRightCorner<3, 3>() *
                                      s.frames[f].camera_R_level;
      CHECK(level_w.diagonal().minCoeff() >= config.sweep_tilt_sigma_rad * config.sweep_tilt_sigma_rad * 0.999);
      CHECK(c.bottomRightCorner<3, 3>().trace() > 10.0 * one.result.covariance.bottomRightCorner<3, 3>().trace());
    }
  }
  MESSAGE("one-frame sweeps located: " << located << " of 5, keeping the centre " << kept_located);
  CHECK(located > 0);
  CHECK(kept_located > 0);
}


TEST_CASE("localizer: without each frame's own lines, a sweep frame left without corners is refused") {
  // Seed 4 of the scene above: the merged lines leave some frame no corner of its own, so it keeps
  // its AHRS attitude and the sweep is refused. (Its run with the frames' own lines is located since
  // their point-to-line residuals; with corner ends only it is refused by the agreement test: below.)
  const test::SweepScene s = test::makeSweepScene(4, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  const SweepRun merged = locateSweep(s, p, sweepConfig(true), false);
  CHECK(std::string(merged.result.reason) == "a frame's attitude is not fixed by its corners");
  CHECK(merged.allocations == 0);
}

TEST_CASE("localizer: a sweep expects only the model lines inside one of its frames (expect_in_sweep_frames)") {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed, 0.3);
    PanoramaDb p;
    // 32 lines the panorama view holds above all frames: 16 found of 48 expected is under 40 %.
    buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p, 32);
    const SweepRun every_line = locateSweep(s, p, sweepConfig(true), true);
    CHECK(std::string(every_line.result.reason) == "too few of the view's lines found");
    CHECK(every_line.result.expected >= 40);
    LocalizerConfig in_frames = sweepConfig(true);
    in_frames.expect_in_sweep_frames = true;
    const SweepRun framed = locateSweep(s, p, in_frames, true);
    MESSAGE("seed " << seed << ": every line " << every_line.result.inliers << "/" << every_line.result.expected
                    << ", in frames " << framed.result.inliers << "/" << framed.result.expected << " "
                    << std::string(framed.result.reason));
    REQUIRE(ok(framed.result.status));
    CHECK(framed.result.expected <= s.edges.size());
    CHECK(framed.errors.position_m < 0.01);
    CHECK(framed.errors.rotation_deg < 0.3);
    CHECK(framed.allocations == 0);
  }
}

TEST_CASE("localizer: a sweep's frames without corners get their attitude from their lines") {
  // Frames 1, 4 and 6 see their edges with no corner end: with corner ends only they keep the AHRS
  // attitude and the sweep is refused; with their lines every frame is within 1 cm / 0.5 deg (seeds 1,
  // 2). Seed 3 stays refused: one of those frames gets no line into the resection (its rotation std
  // is the AHRS prior's), so it is not fixed and the sweep is not guessed.
  const auto cornerless = [](std::uint32_t f) { return f == 1 || f == 4 || f == 6; };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed, 0.3);
    PanoramaDb p;
    buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
    const SweepRun lines = locateSweep(s, p, sweepConfig(true), true, cornerless);
    LocalizerConfig corners = sweepConfig(true);
    corners.sweep_line_residuals = false;
    const SweepRun corners_only = locateSweep(s, p, corners, true, cornerless);
    MESSAGE("seed " << seed << ": with lines " << std::string(lines.result.reason) << " " << lines.errors.position_m
                    << " m / " << lines.errors.rotation_deg << " deg; corner ends only "
                    << std::string(corners_only.result.reason));
    CHECK(std::string(corners_only.result.reason) == "a frame's attitude is not fixed by its corners");
    CHECK(lines.allocations == 0);
    if (seed == 3) {
      CHECK(std::string(lines.result.reason) == "a frame's attitude is not fixed by its corners");
      continue;
    }
    REQUIRE(ok(lines.result.status));
    CHECK(lines.errors.position_m < 0.01);
    CHECK(lines.errors.rotation_deg < 0.5);
  }
}

TEST_CASE("localizer: seed 4's sweep is located with the frames' lines, refused with corner ends only") {
  const test::SweepScene s = test::makeSweepScene(4, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig corners = sweepConfig(true);
  corners.sweep_line_residuals = false;
  const SweepRun lines = locateSweep(s, p, sweepConfig(true), true), corners_only = locateSweep(s, p, corners, true);
  MESSAGE("seed 4: with lines " << std::string(lines.result.reason) << " " << lines.errors.position_m << " m / "
                                << lines.errors.rotation_deg << " deg (rms " << lines.result.rms_px << "); corners only "
                                << std::string(corners_only.result.reason) << " (rms " << corners_only.result.rms_px << ")");
  CHECK(std::string(corners_only.result.reason) == "the resection leaves the lines' pose");
  REQUIRE(ok(lines.result.status));
  CHECK(lines.errors.position_m < 0.01);
  CHECK(lines.errors.rotation_deg < 0.5);
  CHECK(lines.allocations == 0);
}

namespace {

// Every frame's image segments of the scene's horizontal structure (sweep_scene.hpp), exact: the
// model's x and y axes, which the database gives as its wall directions.
std::vector<QuerySegment> horizontalSegments(const test::SweepScene& s) {
  std::vector<QuerySegment> segments;
  for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
    for (const test::SweepWallEdge& w : test::sweepWallEdges(s)) {
      Eigen::Vector2d uv[2];
      if (test::sweepImageSegment(s, f, w.a, w.b, uv)) segments.push_back(QuerySegment{uv[0], uv[1], std::uint16_t(f)});
    }
  }
  return segments;
}

void setWallDirections(PanoramaDb* p) {
  const Eigen::Matrix3d level_R_model = levelRModel(p->db.up);
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d l = level_R_model * Eigen::Vector3d::Unit(axis);
    p->db.wall_azimuth_rad[axis] = std::fmod(std::atan2(l.y(), l.x()) + 2.0 * 3.14159265358979323846, 3.14159265358979323846);
  }
  p->db.wall_direction_count = 2;
}

}  // namespace

TEST_CASE("localizer: vanishing points fix the pitch of seed 3's cornerless frame, which its lines do not") {
  // Seed 3: one of the cornerless frames 1, 4, 6 gets no line into the resection and is refused
  // (above). With every frame's horizontal segments and the database's wall directions the sweep is
  // located, every frame within 1 cm / 0.5 deg; without the directions (a database before session 8)
  // nothing changes.
  const auto cornerless = [](std::uint32_t f) { return f == 1 || f == 4 || f == 6; };
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  const std::vector<QuerySegment> segments = horizontalSegments(s);
  const Span<const QuerySegment> query_segments(segments.data(), segments.size());
  LocalizerConfig config = sweepConfig(true);
  config.sweep_vanishing_points = true;
  const SweepRun no_directions = locateSweep(s, p, config, true, cornerless, query_segments);
  setWallDirections(&p);
  const SweepRun vanishing = locateSweep(s, p, config, true, cornerless, query_segments);
  const SweepRun off = locateSweep(s, p, sweepConfig(true), true, cornerless, query_segments);
  MESSAGE("seed 3, " << segments.size() << " segments: with vanishing points " << std::string(vanishing.result.reason)
                     << " " << vanishing.errors.position_m << " m / " << vanishing.errors.rotation_deg
                     << " deg; off " << std::string(off.result.reason));
  CHECK(std::string(off.result.reason) == "a frame's attitude is not fixed by its corners");
  CHECK(std::string(no_directions.result.reason) == "a frame's attitude is not fixed by its corners");
  REQUIRE(ok(vanishing.result.status));
  CHECK(vanishing.errors.position_m < 0.01);
  CHECK(vanishing.errors.rotation_deg < 0.5);
  CHECK(vanishing.allocations == 0);
}

TEST_CASE("localizer: with sweep_unfixed_frames_unposed a frame without a fixed attitude gets no pose, the rest do") {
  // Seed 3 again, without vanishing points: a cornerless frame keeps its AHRS attitude, so the
  // sweep is refused; with the option that frame alone gets no pose, every other one is within
  // 2 cm / 0.5 deg and the reference frame is one of them. Frames all on their AHRS attitude (no
  // per-frame fit) give no frame a pose: refused either way.
  const auto cornerless = [](std::uint32_t f) { return f == 1 || f == 4 || f == 6; };
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig config = sweepConfig(true);
  const SweepRun refused = locateSweep(s, p, config, true, cornerless);
  config.sweep_unfixed_frames_unposed = true;
  const SweepRun unposed = locateSweep(s, p, config, true, cornerless);
  config.sweep_frame_tilt = config.sweep_frame_yaw = false;
  const SweepRun level = locateSweep(s, p, config, true, cornerless);
  MESSAGE("seed 3: " << unposed.posed_frames << " of " << s.frames.size() << " frames posed, "
                     << unposed.errors.position_m << " m / " << unposed.errors.rotation_deg << " deg");
  CHECK(std::string(refused.result.reason) == "a frame's attitude is not fixed by its corners");
  REQUIRE(ok(unposed.result.status));
  CHECK(unposed.posed_frames >= 1);
  CHECK(unposed.posed_frames < s.frames.size());
  CHECK(unposed.reference_posed);
  CHECK(unposed.errors.position_m < 0.02);
  CHECK(unposed.errors.rotation_deg < 0.5);
  CHECK(unposed.allocations == 0);
  CHECK(std::string(level.result.reason) == "no frame's attitude is fixed by its corners");
}

TEST_CASE("localizer: a sweep whose frames' yaw differences are off by ~1 deg is located with each frame's azimuth offset") {
  // 1-deg yaw-difference noise per frame (the AHRS sigma the sweep pose assumes): the consistency
  // test's one 4-DoF pose leaves the lines of frames whose yaw is off outside 3 x 0.004 rad, and
  // seeds 3, 19, 33, 36 and 37 are refused with 10-11 consistent lines of 16 (min_inliers_sweep 12).
  // With sweep_verify_frame_yaw each frame's lines are matched again after its own azimuth offset:
  // 15-16 lines, every frame within 1 cm / 0.7 deg. Against a database of another scene's room
  // (a wrong place) the offsets still find too few lines. Zero allocations.
  LocalizerConfig frame_yaw = sweepConfig(true);
  frame_yaw.sweep_verify_frame_yaw = true;
  for (const unsigned seed : {3u, 19u, 33u, 36u, 37u}) {
    CAPTURE(seed);
    const test::SweepScene s = test::makeSweepScene(seed, 1.0);
    PanoramaDb p;
    buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
    const SweepRun one_pose = locateSweep(s, p, sweepConfig(true), true);
    const SweepRun offsets = locateSweep(s, p, frame_yaw, true);
    MESSAGE("seed " << seed << ": one pose " << std::string(one_pose.result.reason) << " " << one_pose.result.inliers
                    << "/" << one_pose.result.expected << "; frame offsets " << std::string(offsets.result.reason)
                    << " " << offsets.result.inliers << "/" << offsets.result.expected << " "
                    << offsets.errors.position_m << " m / " << offsets.errors.rotation_deg << " deg");
    CHECK(std::string(one_pose.result.reason) == "too few consistent lines");
    REQUIRE(ok(offsets.result.status));
    CHECK(offsets.result.inliers >= 15);
    CHECK(offsets.posed_frames == s.frames.size());
    CHECK(offsets.errors.position_m < 0.01);
    CHECK(offsets.errors.rotation_deg < 0.7);
    CHECK(offsets.allocations == 0);
    // The wrong place: the room of another seed's scene, seen from its own centre.
    const test::SweepScene other = test::makeSweepScene(seed + 100, 1.0);
    PanoramaDb wrong;
    buildDb(other, other.centre, &wrong);
    const SweepRun wrong_place = locateSweep(s, wrong, frame_yaw, true);
    MESSAGE("  wrong place: " << std::string(wrong_place.result.reason) << " " << wrong_place.result.inliers << "/"
                              << wrong_place.result.expected);
    CHECK(!ok(wrong_place.result.status));
    CHECK(wrong_place.allocations == 0);
  }
}

TEST_CASE("localizer: sweep_lofo_max_shift_m refuses a sweep that one frame left out moves beyond the limit") {
  // Seed 3, every frame with corners: the old code locates it within 1 cm. Each frame left out
  // moves the centre by millimetres (the 1-px corner noise): a 5 cm limit keeps it, a 1 mm limit
  // refuses it. Both without allocation (the left-out frame's observations are partitioned in place).
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig config = sweepConfig(true);
  const SweepRun old = locateSweep(s, p, config, true);
  config.sweep_lofo_max_shift_m = 0.05;
  const SweepRun kept = locateSweep(s, p, config, true);
  config.sweep_lofo_max_shift_m = 0.001;
  const SweepRun refused = locateSweep(s, p, config, true);
  MESSAGE("seed 3: largest shift " << kept.result.lofo_shift_m << " m over " << kept.result.lofo_frames
                                   << " frames, " << kept.errors.position_m << " m off; 1 mm: "
                                   << std::string(refused.result.reason));
  REQUIRE(ok(old.result.status));
  CHECK(old.result.lofo_frames == 0);  // not computed without the option
  REQUIRE(ok(kept.result.status));
  CHECK(kept.result.lofo_frames == s.frames.size());
  CHECK(kept.result.lofo_shift_m > 0.001);
  CHECK(kept.result.lofo_shift_m < 0.01);
  CHECK(kept.errors.position_m < 0.01);
  CHECK(kept.errors.position_m == doctest::Approx(old.errors.position_m));  // the frames' poses are the full solve's
  CHECK(std::string(refused.result.reason) == "leaving one frame out moves the position");
  CHECK(kept.allocations == 0);
  CHECK(refused.allocations == 0);
}

TEST_CASE("localizer: sweep_same_place_ambiguity_ratio refuses a merged sweep whose rival is that close, only with merging") {
  // Seed 3's sweep has a distinct rival with half the best's lines (8 of 16): located under the
  // default ratio 0.8, also with same-place merging at 0.5 m (the rival is further). A same-place
  // ratio of 0.45 refuses it as ambiguous, but only when merging is on: without it the field
  // changes nothing.
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig config = sweepConfig(true);
  config.sweep_same_place_m = 0.5;
  const SweepRun merged = locateSweep(s, p, config, true);
  config.sweep_same_place_ambiguity_ratio = 0.45;
  const SweepRun strict = locateSweep(s, p, config, true);
  config.sweep_same_place_m = 0.0;
  const SweepRun unmerged = locateSweep(s, p, config, true);
  MESSAGE("seed 3: runner-up " << merged.result.runner_up << " of " << merged.result.inliers << "; 0.45: "
                               << std::string(strict.result.reason));
  REQUIRE(ok(merged.result.status));
  REQUIRE(merged.result.runner_up > 0);
  CHECK(double(merged.result.runner_up) >= 0.45 * double(merged.result.inliers));
  CHECK(std::string(strict.result.reason) == "ambiguous: another pose fits nearly as well");
  CHECK(ok(unmerged.result.status));
  CHECK(strict.allocations == 0);
}

TEST_CASE("localizer: initialized again without sweep_verify_frame_yaw, it keeps nothing of the old arena") {
  // The first init carves the per-frame azimuth offsets from arena A; the second, without the option,
  // from B. A is then filled with NaN: a localizer still reading its offsets would match no line.
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig with_offsets = sweepConfig(true), plain = sweepConfig(true);
  with_offsets.sweep_verify_frame_yaw = true;
  std::vector<double> a((Localizer::arenaBytes(with_offsets, p.db) + sizeof(double)) / sizeof(double));
  std::vector<unsigned char> b(Localizer::arenaBytes(plain, p.db));
  Arena arena_a(reinterpret_cast<unsigned char*>(a.data()), a.size() * sizeof(double)), arena_b(b.data(), b.size());
  Localizer localizer;
  REQUIRE(ok(localizer.init(with_offsets, p.db, &arena_a)));
  REQUIRE(ok(localizer.init(plain, p.db, &arena_b)));
  std::fill(a.begin(), a.end(), std::numeric_limits<double>::quiet_NaN());
  SweepLines lines;
  const LocateQuery q = sweepQuery(s, nullptr, true, &lines);
  LocateResult again;
  REQUIRE(ok(localizer.locate(q, LocateMethod::kEnhanced, &again)));
  const SweepRun fresh = locateSweep(s, p, plain, true);
  CHECK(std::string(again.reason) == std::string(fresh.result.reason));
  CHECK(again.inliers == fresh.result.inliers);
  CHECK(ok(again.status));
}

// The sweep of the first seed (1-12) this resection locates (most are refused by the one-frame P2P),
// with its scene and database; the last seed's refusal when none is.
namespace {
SweepRun firstLocatedSweep(bool all_frames, test::SweepScene* s, PanoramaDb* p) {
  SweepRun run;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    *s = test::makeSweepScene(seed, 0.3);
    *p = PanoramaDb();
    buildDb(*s, s->centre + Eigen::Vector3d(0.1, -0.05, 0.0), p);
    run = locateSweep(*s, *p, sweepConfig(all_frames), true);
    if (ok(run.result.status)) break;
  }
  return run;
}
}  // namespace

// covariance_map_sigma_m (position_uncertainty.hpp mapCovariance): the located poses stay bit for bit,
// their covariances grow by at least the map's translation in every frame (all frames) and in the
// P2P's (one frame); 0 is the resection's covariance itself. No allocation either way.
TEST_CASE("localizer: covariance_map_sigma_m adds the map's error to every reported covariance, nothing else") {
  const double sigma = 0.05;
  for (const bool all_frames : {true, false}) {
    CAPTURE(all_frames);
    test::SweepScene s;
    PanoramaDb p;
    const SweepRun before = firstLocatedSweep(all_frames, &s, &p);
    LocalizerConfig with_map = sweepConfig(all_frames);
    with_map.covariance_map_sigma_m = sigma;
    const SweepRun after = locateSweep(s, p, with_map, true);
    REQUIRE(ok(before.result.status));
    REQUIRE(ok(after.result.status));
    CHECK(after.allocations == 0);
    CHECK(after.result.camera_T_model.rotation == before.result.camera_T_model.rotation);
    CHECK(after.result.camera_T_model.translation == before.result.camera_T_model.translation);
    REQUIRE(after.frame_covariances.size() == before.frame_covariances.size());
    std::vector<Matrix6d> covariances = before.frame_covariances;
    covariances.push_back(before.result.covariance);
    std::vector<Matrix6d> grown = after.frame_covariances;
    grown.push_back(after.result.covariance);
    for (std::size_t f = 0; f < grown.size(); ++f) {
      const Matrix6d added = grown[f] - covariances[f];
      CHECK(added.topLeftCorner<3, 3>().trace() > 3.0 * sigma * sigma * 0.999);
      CHECK(added.bottomRightCorner<3, 3>().trace() > 0.0);  // the turn about the control points
      CHECK(added.isApprox(added.transpose()));
    }
    LocalizerConfig zero = sweepConfig(all_frames);
    zero.covariance_map_sigma_m = 0.0;
    const SweepRun same = locateSweep(s, p, zero, true);
    CHECK(same.result.covariance == before.result.covariance);
    CHECK(same.frame_covariances == before.frame_covariances);
    // A database that knows its map's error (mapfix-db --map-sigma) gives the same, unless the
    // configuration says otherwise.
    PanoramaDb surveyed = p;
    surveyed.db.map_sigma_m = sigma;
    const SweepRun from_db = locateSweep(s, surveyed, sweepConfig(all_frames), true);
    CHECK(from_db.result.covariance == after.result.covariance);
    CHECK(from_db.frame_covariances == after.frame_covariances);
    LocalizerConfig twice = with_map;
    twice.covariance_map_sigma_m = 2.0 * sigma;
    const SweepRun config_wins = locateSweep(s, surveyed, twice, true);
    CHECK(config_wins.result.covariance.topLeftCorner<3, 3>().trace() >
          after.result.covariance.topLeftCorner<3, 3>().trace());
  }
}

// covariance_min_rms_px (position_uncertainty.hpp resectionCovarianceWithMinRms), through the
// one-frame resection (finishSingle, the path of every single frame): a floor above the fit's RMS
// scales the reported covariance by (floor / RMS)^2 and changes nothing else; one below it leaves
// every bit. No allocation.
TEST_CASE("localizer: covariance_min_rms_px widens a fit closer than it, only the covariance") {
  test::SweepScene s;
  PanoramaDb p;
  const SweepRun before = firstLocatedSweep(false, &s, &p);
  REQUIRE(ok(before.result.status));
  REQUIRE(before.result.rms_px > 0.0);
  LocalizerConfig wide = sweepConfig(false), below = sweepConfig(false);
  wide.covariance_min_rms_px = 2.0 * before.result.rms_px;
  below.covariance_min_rms_px = 0.5 * before.result.rms_px;
  const SweepRun widened = locateSweep(s, p, wide, true);
  const SweepRun same = locateSweep(s, p, below, true);
  REQUIRE(ok(widened.result.status));
  CHECK(widened.allocations == 0);
  CHECK(widened.result.camera_T_model.rotation == before.result.camera_T_model.rotation);
  CHECK(widened.result.camera_T_model.translation == before.result.camera_T_model.translation);
  CHECK(std::string(widened.result.reason) == std::string(before.result.reason));
  CHECK(widened.result.covariance.isApprox(4.0 * before.result.covariance, 1e-12));
  CHECK(same.result.covariance == before.result.covariance);
}

// covariance_ahrs_own_sigma and covariance_map_point_sigma_m (SweepPose::frameReportedCovariance):
// only the reported frame covariances change; the pose, its reason and which frames are posed (the
// frame-attitude refusal reads neither option: SweepPose::frameAttitudeCovariance) stay bit for bit.
// No allocation.
TEST_CASE("localizer: the reported sweep covariance's AHRS and point terms change nothing else") {
  const test::SweepScene s = test::makeSweepScene(3, 0.3);
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig scaled = sweepConfig(true);
  scaled.covariance_ahrs_own_sigma = false;
  const SweepRun before = locateSweep(s, p, scaled, true);
  LocalizerConfig own = sweepConfig(true), points = sweepConfig(true);
  points.covariance_map_point_sigma_m = 0.03;
  REQUIRE(own.covariance_ahrs_own_sigma);  // the default
  for (const LocalizerConfig& config : {own, points}) {
    const SweepRun after = locateSweep(s, p, config, true);
    REQUIRE(ok(before.result.status));
    REQUIRE(ok(after.result.status));
    CHECK(after.allocations == 0);
    CHECK(std::string(after.result.reason) == std::string(before.result.reason));
    CHECK(after.result.reference_frame == before.result.reference_frame);
    CHECK(after.posed_frames == before.posed_frames);
    CHECK(after.result.camera_T_model.rotation == before.result.camera_T_model.rotation);
    CHECK(after.result.camera_T_model.translation == before.result.camera_T_model.translation);
    REQUIRE(after.frame_covariances.size() == before.frame_covariances.size());
    CHECK(after.frame_covariances != before.frame_covariances);
    CHECK(after.result.covariance == after.frame_covariances[after.result.reference_frame]);
  }
  const SweepRun with_points = locateSweep(s, p, points, true), without = locateSweep(s, p, own, true);
  for (std::size_t f = 0; f < with_points.frame_covariances.size(); ++f) {
    CHECK(with_points.frame_covariances[f].topLeftCorner<3, 3>().trace() >
          without.frame_covariances[f].topLeftCorner<3, 3>().trace());
  }
}

namespace {

constexpr std::uint32_t kAhrsOff = 4;

bool cornerless146(std::uint32_t f) { return f == 1 || f == 4 || f == 6; }

// Seed 1 with the given AHRS / yaw-difference (deg) and corner (px) noise, frame kAhrsOff's AHRS
// pitch 1.5 deg off; frames 1, 4, 6 without corners and, with corner ends only, nothing but the AHRS
// holding their attitude.
struct AhrsOnlyRuns {
  SweepRun refused, unposed, scaled;  // default; sweep_unfixed_frames_unposed; that, reporting scaled
};

AhrsOnlyRuns locateAhrsOnlyFrames(double ahrs_deg, double corner_px) {
  test::SweepScene s = test::makeSweepScene(1, ahrs_deg, ahrs_deg, corner_px);
  const Eigen::Matrix3d pitch_off = Eigen::AngleAxisd(1.5 * test::kSweepDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  s.frames[kAhrsOff].camera_R_level = pitch_off * s.frames[kAhrsOff].camera_R_level;
  PanoramaDb p;
  buildDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig config = sweepConfig(true);
  config.sweep_line_residuals = false;
  AhrsOnlyRuns runs;
  runs.refused = locateSweep(s, p, config, true, cornerless146);
  config.sweep_unfixed_frames_unposed = true;
  runs.unposed = locateSweep(s, p, config, true, cornerless146);
  config.covariance_ahrs_own_sigma = false;  // reports the sigma0^2-scaled covariance: the refusal's before
  runs.scaled = locateSweep(s, p, config, true, cornerless146);
  return runs;
}

}  // namespace

// Session 11: the frame-attitude refusal (sweep_max_rotation_std_rad) reads the AHRS at its own sigma
// (SweepPose::frameAttitudeCovariance). A sweep that fits to a twentieth of a pixel (corners 0.05 px
// off, the AHRS 0.1 deg): the sigma0^2-scaled covariance (sigma0 0.05) put the AHRS-only frames'
// rotation std at a twentieth of the AHRS's, under the 0.57 deg limit, and the sweep was located with
// frame 4 1.5 deg off. With exact data (sigma0 ~1e-14) the covariance cannot be computed: refused.
TEST_CASE("localizer: a sweep frame whose attitude only the AHRS gives is not fixed however well the sweep fits") {
  const AhrsOnlyRuns fine = locateAhrsOnlyFrames(0.1, 0.05);
  REQUIRE(ok(fine.unposed.result.status));
  REQUIRE(fine.unposed.frame_rotation_std_deg.size() == 8);
  REQUIRE(fine.scaled.frame_rotation_std_deg.size() == 8);
  MESSAGE("sigma0 " << fine.unposed.result.rms_px << "; refusing: " << std::string(fine.refused.result.reason)
                    << "; unposed: " << fine.unposed.posed_frames << " of 8 frames posed, worst "
                    << fine.unposed.errors.rotation_deg << " deg; frame 4 std " << fine.unposed.frame_rotation_std_deg[kAhrsOff]
                    << " deg (sigma0-scaled " << fine.scaled.frame_rotation_std_deg[kAhrsOff] << "), posed "
                    << fine.unposed.frame_posed[kAhrsOff]);
  CHECK(fine.unposed.result.rms_px < 0.2);  // control_sigma_px 1: sigma0 < 0.2
  CHECK(fine.scaled.frame_rotation_std_deg[kAhrsOff] < 0.57);  // the hole: the scaled std passed the limit
  CHECK(fine.unposed.frame_rotation_std_deg[kAhrsOff] > 1.0);  // the AHRS's own ~1 deg per axis
  CHECK(std::string(fine.refused.result.reason) == "a frame's attitude is not fixed by its corners");
  for (std::uint32_t f = 0; f < 8; ++f) {
    CAPTURE(f);
    CHECK(fine.unposed.frame_posed[f] == !cornerless146(f));
    CHECK(fine.scaled.frame_posed[f] == fine.unposed.frame_posed[f]);  // the report's choice does not move it
  }
  CHECK(fine.unposed.errors.rotation_deg < 0.3);
  CHECK(fine.refused.allocations == 0);
  CHECK(fine.unposed.allocations == 0);

  const AhrsOnlyRuns exact = locateAhrsOnlyFrames(0.0, 0.0);
  MESSAGE("exact: rms " << exact.unposed.result.rms_px << " px, " << std::string(exact.refused.result.reason) << "; unposed: "
                        << std::string(exact.unposed.result.reason));
  CHECK(std::string(exact.refused.result.reason) == "a frame's attitude is not fixed by its corners");
  CHECK(std::string(exact.unposed.result.reason) == "no frame's attitude is fixed by its corners");
  CHECK(exact.unposed.result.rms_px < 1e-9);
  CHECK(exact.unposed.allocations == 0);
}

namespace {

constexpr std::uint32_t kShadowEvery = 4;
constexpr double kShadowM = 0.06;

// Seed 1's database with a short second model edge (0.3 m, too short for the enhanced series, as
// buildDb's high edges) whose top corner is 6 cm beside the top corner of every fourth edge: a few
// pixels away in the frames, inside the end tolerance, as the block's pilaster edges seen along the
// facade. shadowed(): a corner of such an edge's matched partner.
bool shadowed(const test::SweepScene& s, const Eigen::Vector3d& p_model) {
  for (std::uint32_t e = 0; e < s.edges.size(); e += kShadowEvery) {
    if ((p_model - s.edges[e].top).norm() < 1e-9 || (p_model - s.edges[e].bottom).norm() < 1e-9) return true;
  }
  return false;
}

void buildShadowedDb(const test::SweepScene& s, const Eigen::Vector3d& centre, PanoramaDb* p) {
  for (std::uint32_t e = 0; e < s.edges.size(); ++e) p->lines.push_back(test::panoramaLine(s.edges[e], e, centre));
  for (std::uint32_t e = 0; e < s.edges.size(); e += kShadowEvery) {
    const Eigen::Vector3d radial = (s.edges[e].bottom - s.centre).normalized();
    const Eigen::Vector3d top = s.edges[e].top + kShadowM * Eigen::Vector3d(-radial.y(), radial.x(), 0.0);
    const test::SweepEdge shadow{top, top - Eigen::Vector3d(0, 0, 0.3), s.edges[e].side};
    p->lines.push_back(test::panoramaLine(shadow, std::uint32_t(s.edges.size() + e), centre));
  }
  bindPanorama(centre, p);
  p->db.up = UpAxis::kPosZ;
}

struct CornerRun {
  LocateResult result;
  std::size_t points = 0, shadowed_points = 0, misplaced_points = 0, allocations = 0;
};

// Each control point of the last sweep against the truth: a corner of a shadowed pair, or one
// whose model point does not project (under the truth) within 2 px of its image point.
CornerRun locateCounting(const test::SweepScene& s, const PanoramaDb& p, const LocalizerConfig& config) {
  test::InitializedLocalizer initialized(config, p.db);
  Localizer& localizer = initialized.localizer;
  SweepLines lines;
  const LocateQuery q = sweepQuery(s, nullptr, true, &lines);
  CornerRun run;
  {
    mapfix::test::AllocationScope scope;
    REQUIRE(ok(localizer.locate(q, LocateMethod::kEnhanced, &run.result)));
    run.allocations = scope.count();
  }
  for (const SweepControlPoint& c : localizer.sweepControlPoints()) {
    ++run.points;
    run.shadowed_points += shadowed(s, c.p_model) ? 1 : 0;
    Eigen::Vector2d uv;
    const bool projects = s.camera.project(s.truth[c.frame].apply(c.p_model), &uv, 0.1);
    run.misplaced_points += !projects || (uv - c.uv_px).norm() > 2.0 ? 1 : 0;
  }
  return run;
}

}  // namespace

TEST_CASE("localizer: sweep_unique_corners takes no corner end that a second model edge's corner lies next to") {
  const test::SweepScene s = test::makeSweepScene(1, 0.3);
  PanoramaDb p;
  buildShadowedDb(s, s.centre + Eigen::Vector3d(0.1, -0.05, 0.0), &p);
  LocalizerConfig config = sweepConfig(true);
  const CornerRun all = locateCounting(s, p, config);
  config.sweep_unique_corners = true;
  const CornerRun unique = locateCounting(s, p, config);
  MESSAGE("all corners: " << std::string(all.result.reason) << ", " << all.points << " points, " << all.shadowed_points
                          << " of shadowed edges, " << all.misplaced_points << " misplaced; unique: "
                          << std::string(unique.result.reason) << ", " << unique.points << " points, "
                          << unique.shadowed_points << " of shadowed edges, " << unique.misplaced_points << " misplaced");
  // Without the option the resection takes the shadowed edges' ends and some of the short edges'
  // corners for them (6 cm off: misplaced); with it neither, and it keeps every other point.
  CHECK(all.shadowed_points > 0);
  CHECK(all.misplaced_points > 0);
  CHECK(unique.shadowed_points == 0);
  CHECK(unique.misplaced_points == 0);
  CHECK(unique.points + all.shadowed_points + all.misplaced_points >= all.points);
  CHECK(ok(unique.result.status));
  CHECK(unique.allocations == 0);
  CHECK(all.allocations == 0);
}
