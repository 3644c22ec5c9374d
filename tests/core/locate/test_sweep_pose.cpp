// A sweep's pose from all its frames (sweep_pose.hpp) against session 5's one-frame P2P: exact
// model corners projected into 8 frames of a yaw sweep whose AHRS roll/pitch are off by ~1 deg and
// whose yaw differences are off by ~1 deg.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "alloc_counter.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/locate/sweep_pose.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix_test.hpp"
#include "sweep_scene.hpp"

using namespace mapfix;

namespace {

using test::FrameErrors;
using test::SweepScene;

std::vector<SweepControlPoint> controlPoints(const SweepScene& s) {
  std::vector<SweepControlPoint> points;
  for (const test::SweepCorner& c : s.corners) {
    const test::SweepEdge& e = s.edges[c.edge];
    points.push_back(SweepControlPoint{c.top ? e.top : e.bottom, c.uv_px, c.frame});
  }
  return points;
}

struct Sweep : SweepScene {
  std::vector<SweepControlPoint> points;
};

Sweep makeSweep(unsigned seed) {
  Sweep s;
  static_cast<SweepScene&>(s) = test::makeSweepScene(seed);
  s.points = controlPoints(s);
  return s;
}

// The linear 4-DoF pose of all corner rays (what the localizer's refits give).
LevelPose linearPose(const Sweep& s, const Camera& camera, const Eigen::Matrix3d& level_R_model) {
  std::vector<BearingPoint> bearings;
  for (const SweepControlPoint& c : s.points) {
    const Eigen::Vector3d ray = s.frames[c.frame].camera_R_level.transpose() * camera.unproject(c.uv_px);
    bearings.push_back(BearingPoint{ray.normalized(), c.p_model});
  }
  LevelPose pose;
  REQUIRE(solveLevelPose(Span<const BearingPoint>(bearings.data(), bearings.size()), level_R_model, &pose));
  return pose;
}

// Session 5: a Huber P2P of the frame with most points, the others from its level pose.
FrameErrors oneFrameResection(const Sweep& s, const Camera& camera, const Eigen::Matrix3d& level_R_model,
                         const LevelPose& initial) {
  std::vector<int> counts(s.frames.size(), 0);
  for (const SweepControlPoint& c : s.points) ++counts[c.frame];
  const auto ref = std::uint32_t(std::max_element(counts.begin(), counts.end()) - counts.begin());
  std::vector<PointObservation> obs;
  for (const SweepControlPoint& c : s.points) {
    if (c.frame == ref) obs.push_back(PointObservation{c.p_model, c.uv_px, 1.0});
  }
  ResectionOptions options;
  options.loss = RobustLoss::kHuber;
  P2pResection p2p;
  REQUIRE(ok(p2p.init(64, options)));
  const ResectionResult r = p2p.solve(camera, Span<const PointObservation>(obs.data(), obs.size()),
                                      initial.cameraTModel(level_R_model, s.frames[ref].camera_R_level));
  REQUIRE(r.ok());
  const LevelPose level = levelPoseFrom(r.camera_T_model, level_R_model, s.frames[ref].camera_R_level);
  FrameErrors e;
  for (std::uint32_t f = 0; f < s.frames.size(); ++f)
    e.add(f == ref ? r.camera_T_model : level.cameraTModel(level_R_model, s.frames[f].camera_R_level), s.truth[f]);
  return e;
}

// A SweepPose sized for `frames` frames, on the sweeps' camera and up axis.
struct Solver {
  explicit Solver(std::size_t frames) : memory(SweepPose::arenaBytes(frames)), arena(memory.data(), memory.size()) {
    REQUIRE(ok(sweep.init(frames, &arena)));
  }
  SweepPoseResult solve(const Sweep& s, const LevelPose& initial, const SweepPoseOptions& options) {
    return sweep.solve(camera, Span<const SweepControlPoint>(s.points.data(), s.points.size()),
                       Span<const QueryFrame>(s.frames.data(), s.frames.size()), level_R_model, initial, options);
  }
  // The same, checking that it allocates nothing (the reported covariance's second pass included).
  SweepPoseResult solveWithoutAllocating(const Sweep& s, const LevelPose& initial, const SweepPoseOptions& options) {
    SweepPoseResult r;
    std::size_t allocations = 0;
    {
      mapfix::test::AllocationScope scope;
      r = solve(s, initial, options);
      allocations = scope.count();
    }
    CHECK(allocations == 0);
    return r;
  }
  std::vector<unsigned char> memory;
  Arena arena;
  SweepPose sweep;
  const Camera camera = Camera(test::sweepIntrinsics());
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
};

}  // namespace

TEST_CASE("sweep pose: all frames' corners fit every frame's pose where the one-frame resection does not") {
  Solver solver(16);
  const Camera& camera = solver.camera;
  const Eigen::Matrix3d& level_R_model = solver.level_R_model;
  const SweepPose& sweep = solver.sweep;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    const Sweep s = makeSweep(seed);
    const LevelPose initial = linearPose(s, camera, level_R_model);
    const SweepPoseResult r = solver.solveWithoutAllocating(s, initial, SweepPoseOptions());
    REQUIRE(r.status == Status::kOk);
    CHECK(r.rms_px < 1.0);  // 0.5 px noise: the model explains the corners
    FrameErrors all, linear;
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      all.add(sweep.framePose(f), s.truth[f]);
      linear.add(initial.cameraTModel(level_R_model, s.frames[f].camera_R_level), s.truth[f]);
    }
    const FrameErrors one = oneFrameResection(s, camera, level_R_model, initial);
    MESSAGE("seed " << seed << ": all frames " << all.position_m << " m / " << all.rotation_deg
                    << " deg, one frame " << one.position_m << " m / " << one.rotation_deg << " deg, linear "
                    << linear.position_m << " m / " << linear.rotation_deg << " deg");
    CHECK(all.position_m < 0.01);
    CHECK(all.rotation_deg < 0.3);
    // The one-frame resection leaves the other frames on their AHRS tilt: about a degree off.
    CHECK(one.rotation_deg > 0.5);
    // The covariance of every frame: symmetric, positive, and the truth within 4 sigma.
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      const Matrix6d& c = sweep.frameCovariance(f);
      CHECK((c - c.transpose()).norm() < 1e-12 * c.norm());
      CHECK(c.diagonal().minCoeff() > 0.0);
      const PoseStdDev sd = poseStdDev(sweep.framePose(f), c);
      const Vector6d d = poseDifference(sweep.framePose(f), s.truth[f]);
      CHECK(d.tail<3>().norm() < 4.0 * sd.rotation_camera_rad.norm() + 1e-4);
    }
  }
}

TEST_CASE("sweep pose: with the corrections off each frame keeps its AHRS attitude") {
  Solver solver(8);
  const Camera& camera = solver.camera;
  const Eigen::Matrix3d& level_R_model = solver.level_R_model;
  SweepPose& sweep = solver.sweep;
  const Sweep s = makeSweep(3);
  SweepPoseOptions options;
  options.estimate_tilt = options.estimate_yaw = false;
  const SweepPoseResult r = solver.solve(s, linearPose(s, camera, level_R_model), options);
  REQUIRE(r.status == Status::kOk);
  CHECK(r.rms_px > 2.0);  // ~1 deg of AHRS error per frame is ~7 px at f = 400
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    CHECK(sweep.frameCorrection(f).norm() == 0.0);
    const Pose expected = r.pose.cameraTModel(level_R_model, s.frames[f].camera_R_level);
    CHECK((sweep.framePose(f).rotation - expected.rotation).norm() < 1e-12);
    // The AHRS error the frame keeps is in its covariance: at least the 1-deg sigma of each axis.
    const PoseStdDev sd = poseStdDev(sweep.framePose(f), sweep.frameCovariance(f));
    CHECK(sd.rotation_camera_rad.norm() > std::sqrt(3.0) * options.tilt_sigma_rad * 0.999);
  }
  // Refusals: too few points, more frames than init() sized for, a point of a frame not given.
  CHECK(sweep.solve(camera, Span<const SweepControlPoint>(s.points.data(), 3),
                    Span<const QueryFrame>(s.frames.data(), s.frames.size()), level_R_model, r.pose, options)
            .status == Status::kDegenerate);
  std::vector<QueryFrame> many(9);
  CHECK(sweep.solve(camera, Span<const SweepControlPoint>(s.points.data(), s.points.size()),
                    Span<const QueryFrame>(many.data(), many.size()), level_R_model, r.pose, options)
            .status == Status::kInvalidArgument);
  CHECK(sweep.solve(camera, Span<const SweepControlPoint>(s.points.data(), s.points.size()),
                    Span<const QueryFrame>(s.frames.data(), 2), level_R_model, r.pose, options)
            .status == Status::kInvalidArgument);
}

namespace {

// Frames 1, 4 and 6 of a sweep without corners: each sees its edges as lines only, the image line
// through the two ends of the edge's part inside the image, each with 0.5 px noise (as the corners).
struct LineSweep : Sweep {
  std::vector<SweepLineObservation> lines;
  static bool cornerless(std::uint32_t f) { return f == 1 || f == 4 || f == 6; }
};

LineSweep makeLineSweep(unsigned seed) {
  LineSweep s;
  static_cast<Sweep&>(s) = makeSweep(seed);
  std::mt19937 rng(seed + 100);
  std::normal_distribution<double> n(0.0, 0.5);
  s.points.erase(std::remove_if(s.points.begin(), s.points.end(),
                                [](const SweepControlPoint& c) { return LineSweep::cornerless(c.frame); }),
                 s.points.end());
  for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
    if (!LineSweep::cornerless(f)) continue;
    for (const test::SweepEdge& e : s.edges) {
      // The detected segment: the part of the edge inside the image.
      Eigen::Vector2d uv[2];
      if (!test::sweepImageSegment(s, f, e.bottom, e.top, uv)) continue;
      for (Eigen::Vector2d& p : uv) {
        const double noise_x = n(rng);  // two statements: a defined draw order
        const double noise_y = n(rng);
        p += Eigen::Vector2d(noise_x, noise_y);
      }
      s.lines.push_back(SweepLineObservation{e.top, e.bottom, imageLineThrough(uv[0], uv[1]), f});
    }
  }
  return s;
}

}  // namespace

TEST_CASE("sweep pose: a frame's lines without corners fix its attitude; corner ends alone do not") {
  Solver solver(8);
  const SweepPose& sweep = solver.sweep;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    const LineSweep s = makeLineSweep(seed);
    const LevelPose initial = linearPose(s, solver.camera, solver.level_R_model);
    const SweepPoseOptions options;
    FrameErrors corners_only, with_lines;
    double corners_only_std = 0.0, with_lines_std = 0.0;  // worst frame's rotation std, rad
    REQUIRE(solver.solve(s, initial, options).status == Status::kOk);
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      corners_only.add(sweep.framePose(f), s.truth[f]);
      corners_only_std = std::max(corners_only_std, poseStdDev(sweep.framePose(f), sweep.frameAttitudeCovariance(f)).rotation_camera_rad.norm());
    }
    SweepPoseResult r;
    std::size_t allocations = 0;
    {
      mapfix::test::AllocationScope scope;
      r = solver.sweep.solve(solver.camera, Span<const SweepControlPoint>(s.points.data(), s.points.size()),
                             Span<const QueryFrame>(s.frames.data(), s.frames.size()), solver.level_R_model, initial,
                             options, Span<const SweepLineObservation>(s.lines.data(), s.lines.size()));
      allocations = scope.count();
    }
    REQUIRE(r.status == Status::kOk);
    CHECK(allocations == 0);
    CHECK(r.lines == s.lines.size());
    CHECK(r.rms_px < 1.0);
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      with_lines.add(sweep.framePose(f), s.truth[f]);
      with_lines_std = std::max(with_lines_std, poseStdDev(sweep.framePose(f), sweep.frameAttitudeCovariance(f)).rotation_camera_rad.norm());
    }
    MESSAGE("seed " << seed << ": " << s.lines.size() << " lines in 3 cornerless frames; with lines " << with_lines.position_m
                    << " m / " << with_lines.rotation_deg << " deg (worst rotation std " << with_lines_std
                    << " rad), corners only " << corners_only.position_m << " m / " << corners_only.rotation_deg
                    << " deg (" << corners_only_std << " rad)");
    CHECK(with_lines.position_m < 0.02);  // from the 5 frames' corners: corners only gives the same
    CHECK(with_lines.rotation_deg < 0.5);
    CHECK(with_lines_std < 0.01);  // the localizer's sweep_max_rotation_std_rad
    // The cornerless frames keep their AHRS attitude without the lines.
    CHECK(corners_only.rotation_deg > 0.5);
    CHECK(corners_only_std > 0.01);
  }
}

namespace {

// Frames 1, 4 and 6 again without corners, but each sees one vertical line only (the edge nearest its
// image centre: its yaw and roll, no convergence for the pitch) and the floor and ceiling edges of the
// room's four walls (x and y = centre +- 4 m, z 0 and 2.8 m) as image segments with 0.5 px noise at
// their ends; every frame sees the segments (only the cornerless ones need them).
struct DirectionSweep : Sweep {
  std::vector<SweepLineObservation> lines;
  std::vector<SweepDirectionObservation> directions;
};

DirectionSweep makeDirectionSweep(unsigned seed) {
  DirectionSweep s;
  static_cast<Sweep&>(s) = makeSweep(seed);
  std::mt19937 rng(seed + 200);
  std::normal_distribution<double> n(0.0, 0.5);
  const auto noisy = [&](Eigen::Vector2d* p) {
    const double noise_x = n(rng);  // two statements: a defined draw order
    const double noise_y = n(rng);
    *p += Eigen::Vector2d(noise_x, noise_y);
  };
  s.points.erase(std::remove_if(s.points.begin(), s.points.end(),
                                [](const SweepControlPoint& c) { return LineSweep::cornerless(c.frame); }),
                 s.points.end());
  for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
    if (LineSweep::cornerless(f)) {
      double nearest = 1e9;
      SweepLineObservation line;
      for (const test::SweepEdge& e : s.edges) {
        Eigen::Vector2d uv[2];
        if (!test::sweepImageSegment(s, f, e.bottom, e.top, uv) || std::abs(0.5 * (uv[0] + uv[1]).x() - 319.5) >= nearest) continue;
        nearest = std::abs(0.5 * (uv[0] + uv[1]).x() - 319.5);
        for (Eigen::Vector2d& p : uv) noisy(&p);
        line = SweepLineObservation{e.top, e.bottom, imageLineThrough(uv[0], uv[1]), f};
      }
      REQUIRE(nearest < 1e9);
      s.lines.push_back(line);
    }
    for (const test::SweepWallEdge& w : test::sweepWallEdges(s)) {
      Eigen::Vector2d uv[2];
      if (!test::sweepImageSegment(s, f, w.a, w.b, uv) || (uv[1] - uv[0]).norm() < 30.0) continue;
      for (Eigen::Vector2d& p : uv) noisy(&p);
      s.directions.push_back(SweepDirectionObservation{w.direction, {uv[0], uv[1]}, f});
    }
  }
  return s;
}

}  // namespace

TEST_CASE("sweep pose: horizontal segments' vanishing points fix the pitch of frames without corners") {
  Solver solver(8);
  const SweepPose& sweep = solver.sweep;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    const DirectionSweep s = makeDirectionSweep(seed);
    const LevelPose initial = linearPose(s, solver.camera, solver.level_R_model);
    const SweepPoseOptions options;
    const Span<const SweepLineObservation> lines(s.lines.data(), s.lines.size());
    const auto solve = [&](Span<const SweepDirectionObservation> directions) {
      return solver.sweep.solve(solver.camera, Span<const SweepControlPoint>(s.points.data(), s.points.size()),
                                Span<const QueryFrame>(s.frames.data(), s.frames.size()), solver.level_R_model,
                                initial, options, lines, directions);
    };
    const auto worst = [&](FrameErrors* e) {
      double std_rad = 0.0;
      for (std::size_t f = 0; f < s.frames.size(); ++f) {
        e->add(sweep.framePose(f), s.truth[f]);
        std_rad = std::max(std_rad, poseStdDev(sweep.framePose(f), sweep.frameAttitudeCovariance(f)).rotation_camera_rad.norm());
      }
      return std_rad;
    };
    REQUIRE(solve(Span<const SweepDirectionObservation>()).status == Status::kOk);
    FrameErrors without, with;
    const double without_std = worst(&without);
    SweepPoseResult r;
    std::size_t allocations = 0;
    {
      mapfix::test::AllocationScope scope;
      r = solve(Span<const SweepDirectionObservation>(s.directions.data(), s.directions.size()));
      allocations = scope.count();
    }
    REQUIRE(r.status == Status::kOk);
    CHECK(allocations == 0);
    CHECK(r.directions == s.directions.size());
    CHECK(r.rms_px < 1.0);
    const double with_std = worst(&with);
    MESSAGE("seed " << seed << ": " << s.directions.size() << " segments; with vanishing points " << with.position_m
                    << " m / " << with.rotation_deg << " deg (worst rotation std " << with_std << " rad), without "
                    << without.position_m << " m / " << without.rotation_deg << " deg (" << without_std << " rad)");
    CHECK(with.rotation_deg < 0.3);
    CHECK(with.position_m < 0.02);
    CHECK(with_std < 0.01);  // the localizer's sweep_max_rotation_std_rad
    // Without them (session 7's resection) the cornerless frames' pitch stays on the AHRS, out of
    // that bound in every seed (0.64-1.6 deg).
    CHECK(without.rotation_deg > 0.5);
  }
}

TEST_CASE("sweep pose: the vanishing-point residual is zero on the direction's image and grows off it") {
  const Intrinsics k = test::sweepIntrinsics();
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const Eigen::Vector2d vp(k.fx * d.x() / d.z() + k.cx, k.fy * d.y() / d.z() + k.cy);
  SweepDirectionObservation o;
  o.end_px[0] = vp + Eigen::Vector2d(100, 40);
  o.end_px[1] = vp + Eigen::Vector2d(200, 80);
  double r = 1.0;
  REQUIRE(vanishingResidual(k, d, o, &r));
  CHECK(std::abs(r) < 1e-9);
  REQUIRE(vanishingResidual(k, -d, o, &r));  // a direction and its opposite share the vanishing point
  CHECK(std::abs(r) < 1e-9);
  o.end_px[1] += Eigen::Vector2d(-2.0, 5.0);  // that end moved off the line through the middle
  REQUIRE(vanishingResidual(k, d, o, &r));
  CHECK(std::abs(r) > 1.0);
  // At infinity (direction parallel to the image plane) the vanishing point is a direction.
  o.end_px[0] = Eigen::Vector2d(100, 100);
  o.end_px[1] = Eigen::Vector2d(300, 100);
  REQUIRE(vanishingResidual(k, Eigen::Vector3d::UnitX(), o, &r));
  CHECK(std::abs(r) < 1e-9);
  REQUIRE(vanishingResidual(k, Eigen::Vector3d(1.0, 0.05, 0.0).normalized(), o, &r));
  CHECK(std::abs(r) > 1.0);
}

namespace {

// The rotation's normalized estimation error squared of a frame (3 degrees of freedom: 3 on average
// when the covariance is honest).
double rotationNees(const Pose& estimate, const Matrix6d& covariance, const Pose& truth) {
  const Eigen::Vector3d dw = poseDifference(estimate, truth).tail<3>();
  return dw.dot(covariance.bottomRightCorner<3, 3>().inverse() * dw);
}

// A sweep whose frames 1, 4 and 6 have no corner at all: their attitude is the AHRS's.
Sweep makeCornerlessSweep(unsigned seed) {
  Sweep s = makeSweep(seed);
  s.points.erase(std::remove_if(s.points.begin(), s.points.end(),
                                [](const SweepControlPoint& c) { return LineSweep::cornerless(c.frame); }),
                 s.points.end());
  return s;
}

}  // namespace

TEST_CASE("sweep pose: the reported covariance of frames without corners holds the AHRS's own sigma") {
  // 40 sweeps, each with its own AHRS errors (1 deg per tilt axis, 1 deg per yaw difference, as the
  // priors assume) and 0.5 px corner noise, which the fit's sigma0 (~0.5 of the 1 px sigma) reads.
  Solver solver(8);
  const SweepPose& sweep = solver.sweep;
  double reported_nees = 0.0, fitted_nees = 0.0, with_corners_nees = 0.0;
  double error_sq = 0.0, reported_var = 0.0;
  int cornerless = 0, with_corners = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const Sweep s = makeCornerlessSweep(seed);
    const LevelPose initial = linearPose(s, solver.camera, solver.level_R_model);
    REQUIRE(solver.solveWithoutAllocating(s, initial, SweepPoseOptions()).status == Status::kOk);
    for (std::uint32_t f = 0; f < s.frames.size(); ++f) {
      const Pose& pose = sweep.framePose(f);
      const Matrix6d& reported = sweep.frameReportedCovariance(f);
      CHECK((reported - reported.transpose()).norm() < 1e-12 * reported.norm());
      const double nees = rotationNees(pose, reported, s.truth[f]);
      if (!LineSweep::cornerless(f)) {
        with_corners_nees += nees, ++with_corners;
        continue;
      }
      reported_nees += nees, ++cornerless;
      fitted_nees += rotationNees(pose, sweep.frameCovariance(f), s.truth[f]);
      error_sq += poseDifference(pose, s.truth[f]).tail<3>().squaredNorm();
      reported_var += reported.bottomRightCorner<3, 3>().trace();
    }
  }
  reported_nees /= cornerless, fitted_nees /= cornerless, with_corners_nees /= with_corners;
  const double scatter_over_std = std::sqrt(error_sq / reported_var);
  MESSAGE(cornerless << " cornerless frames: rotation NEES " << reported_nees << " (the sigma0-scaled covariance "
                     << fitted_nees << "), rotation scatter / reported std " << scatter_over_std << "; "
                     << with_corners << " frames with corners: NEES " << with_corners_nees);
  // 120 draws of a chi-square with 3 degrees of freedom: the mean is within 3 +- 0.9 (3 sigma).
  CHECK(reported_nees > 2.1);
  CHECK(reported_nees < 3.9);
  CHECK(scatter_over_std > 0.8);
  CHECK(scatter_over_std < 1.25);
  // Scaled by sigma0^2 (~0.25) the AHRS's sigma reads half what it is.
  CHECK(fitted_nees > 2.0 * reported_nees);
  CHECK(with_corners_nees < 3.9);
}

// ... and not the frame-attitude refusal's (frameAttitudeCovariance: the reported one without it).
TEST_CASE("sweep pose: a point's own map error enters the reported covariance only") {
  Solver solver(8);
  const SweepPose& sweep = solver.sweep;
  const Sweep s = makeCornerlessSweep(7);
  const LevelPose initial = linearPose(s, solver.camera, solver.level_R_model);
  SweepPoseOptions options;
  REQUIRE(solver.solve(s, initial, options).status == Status::kOk);
  std::vector<Pose> poses;
  std::vector<Matrix6d> fitted, reported;
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    poses.push_back(sweep.framePose(f));
    fitted.push_back(sweep.frameCovariance(f));
    reported.push_back(sweep.frameReportedCovariance(f));
    CHECK(sweep.frameAttitudeCovariance(f) == reported[f]);
  }
  options.report_map_point_sigma_m = 0.03;
  REQUIRE(solver.solve(s, initial, options).status == Status::kOk);
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    CAPTURE(f);
    CHECK(sweep.framePose(f).rotation == poses[f].rotation);  // bit for bit: the solve ignores it
    CHECK(sweep.framePose(f).translation == poses[f].translation);
    CHECK(sweep.frameCovariance(f) == fitted[f]);
    CHECK(sweep.frameAttitudeCovariance(f) == reported[f]);
    // 3 cm at 3-5 m is ~3 px at f = 400: every frame's rotation and position less certain.
    const Matrix6d grown = sweep.frameReportedCovariance(f) - reported[f];
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(0.5 * (grown + grown.transpose()));
    CHECK(eigen.eigenvalues().minCoeff() > -1e-12 * reported[f].norm());
    CHECK(grown.topLeftCorner<3, 3>().trace() > 0.0);
    if (!LineSweep::cornerless(f)) CHECK(grown.bottomRightCorner<3, 3>().trace() > 0.0);
  }
}
