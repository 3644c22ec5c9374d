// The tracker end to end on rendered frames of a small scene with known truth.
#include <cmath>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "mapfix/track/tracker.hpp"
#include "mapfix_test.hpp"
#include "test_scenes.hpp"

using namespace mapfix;

namespace {

// The boxes optionally moved as a survey would have them wrong (each box by its own offset).
io::SceneData twoBoxes(const Eigen::Vector3d& off0 = Eigen::Vector3d::Zero(),
                       const Eigen::Vector3d& off1 = Eigen::Vector3d::Zero()) {
  io::SceneBuilder b;
  test::addBox(&b, Eigen::Vector3d(-1.5, -1.0, 0.0) + off0, Eigen::Vector3d(0.0, 1.0, 2.5) + off0, "box");
  test::addBox(&b, Eigen::Vector3d(0.8, -0.5, 0.0) + off1, Eigen::Vector3d(2.0, 0.7, 1.4) + off1, "box");
  return test::finishZUp(&b);
}

Intrinsics testCamera() { return test::pinhole640(500); }

// Camera on a gentle arc 7 m from the scene, looking at it (x right, y down, z forward).
Pose truthAt(int frame) {
  const double a = 0.35 + 0.01 * frame;
  const Eigen::Vector3d centre(7.0 * std::sin(a), -7.0 * std::cos(a), 1.6 + 0.01 * frame);
  return test::lookAtZUp(centre, Eigen::Vector3d(0.2, 0.0, 1.1));
}

struct Renderer {
  explicit Renderer(const io::SceneData& scene) : scene_(scene) {
    config.intrinsics = testCamera();
    config.supersample = 2;
    memory.resize(Rasterizer::arenaBytes(config));
    Arena arena(memory.data(), memory.size());
    REQUIRE(ok(raster.init(config, arena)));
    material_index.assign(scene.triangles.size(), 0);
    materials.push_back(Material());
  }
  std::vector<std::uint8_t> render(const Pose& camera_T_model) {
    std::vector<std::uint8_t> image(640 * 480);
    MaterialView mv{Span<const std::uint16_t>(material_index.data(), material_index.size()),
                    Span<const Material>(materials.data(), materials.size())};
    REQUIRE(ok(raster.render(scene_.view().mesh(), mv, camera_T_model, Lighting(), ImageU8(image.data(), 640, 480))));
    return image;
  }
  const io::SceneData& scene_;
  RasterConfig config;
  std::vector<std::uint8_t> memory;
  Rasterizer raster;
  std::vector<std::uint16_t> material_index;
  std::vector<Material> materials;
};

// A tracker on the two-box scene, sized and initialized as a program would.
struct TrackerFixture {
  explicit TrackerFixture(const TrackerConfig& c = TrackerConfig(), io::SceneData s = twoBoxes())
      : scene(std::move(s)), camera(testCamera()), config(c) {
    memory.resize(Tracker::arenaBytes(config, camera.intrinsics()));
    arena = Arena(memory.data(), memory.size());
    REQUIRE(ok(tracker.init(config, camera, scene.view(), arena)));
  }
  io::SceneData scene;
  Camera camera;
  TrackerConfig config;
  std::vector<std::uint8_t> memory;
  Arena arena;
  Tracker tracker;
};

Matrix6d startCovariance() {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << 1e-4, 1e-4, 1e-4, 4e-4, 4e-4, 4e-4;
  return c;
}

}  // namespace

TEST_CASE("resection covariance maps onto the EKF's pose parametrisation") {
  const Pose p(expSO3(Eigen::Vector3d(0.1, 0.2, -0.3)), Eigen::Vector3d(1, -2, 5));
  Matrix6d cov = Matrix6d::Identity() * 1e-6;
  const Matrix6d ekf = resectionToEkfCovariance(p, cov);
  CHECK(ekf.topLeftCorner<3, 3>().isApprox(Eigen::Matrix3d::Identity() * 1e-6));
  // Translation picks up the lever arm of the rotation: var = 1e-6 (1 + |t|^2 - t_i^2).
  CHECK(ekf(3, 3) == doctest::Approx(1e-6 * (1 + 4 + 25)));
}

TEST_CASE("tracker follows rendered frames of two boxes, without allocating per frame") {
  TrackerFixture fx;
  Tracker& tracker = fx.tracker;
  Renderer renderer(fx.scene);
  // Start 2 cm and 0.5 degree off the truth, as a user's initial pose would be.
  const Pose start = Pose(expSO3(Eigen::Vector3d(0.005, -0.006, 0.004)), Eigen::Vector3d(0.02, -0.01, 0.01)) * truthAt(0);
  REQUIRE(ok(tracker.start(0, start, startCovariance())));

  int tracked = 0;
  double worst_pos_m = 0, worst_rot_deg = 0;
  std::size_t allocations_after_first = 0;
  for (int f = 0; f < 20; ++f) {
    const std::vector<std::uint8_t> image = renderer.render(truthAt(f));
    TrackOutput out;
    const std::size_t allocations = test::trackCounted(&tracker, image.data(), 640, 480, f, &out);
    if (f > 0) allocations_after_first += allocations;
    tracked += out.status == TrackStatus::kTracked ? 1 : 0;
    worst_pos_m = std::max(worst_pos_m, positionError(out.camera_T_model, truthAt(f)));
    worst_rot_deg = std::max(worst_rot_deg, rotationErrorRad(out.camera_T_model, truthAt(f)) * 180 / 3.14159265);
  }
  CHECK(tracked == 20);
  CHECK(worst_pos_m < 0.02);
  CHECK(worst_rot_deg < 0.3);
  CHECK(allocations_after_first == 0);
}

// accept.min_line_share: the first frame from the truth is taken on L of its V visible segments;
// a share asking for L + 1 lines refuses it (predicted), one asking for L takes it, and a cap of L takes
// it whatever the share. Castle-simu's auto starts (docs/TRACKER.md "Automatic start").
TEST_CASE("a pose on less than accept.min_line_share of the visible segments is not taken") {
  auto firstFrame = [](const TrackerConfig& c) {
    TrackerFixture fx(c);
    Renderer renderer(fx.scene);
    REQUIRE(ok(fx.tracker.start(0, truthAt(0), startCovariance())));
    const std::vector<std::uint8_t> image = renderer.render(truthAt(1));
    TrackOutput out;
    (void)test::trackCounted(&fx.tracker, image.data(), 640, 480, 1, &out);
    return out;
  };
  const TrackOutput plain = firstFrame(TrackerConfig());
  REQUIRE(plain.status == TrackStatus::kTracked);
  const int lines = plain.inlier_lines, visible = plain.visible_lines;
  REQUIRE(lines < visible);  // the test needs a share below 1
  TrackerConfig c;
  c.min_line_share = (lines + 0.5) / visible;  // asks for L + 1 lines
  CHECK(firstFrame(c).status == TrackStatus::kPredicted);
  c.min_line_share = (lines - 0.5) / visible;  // asks for L lines
  CHECK(firstFrame(c).status == TrackStatus::kTracked);
  c.min_line_share = 1.0;
  c.line_share_cap = lines;
  CHECK(firstFrame(c).status == TrackStatus::kTracked);
}

TEST_CASE("a frame that shows no model line is predicted, and the tracker is lost past the bound") {
  TrackerFixture fx;
  Tracker& tracker = fx.tracker;
  REQUIRE(ok(tracker.start(0, truthAt(0), startCovariance())));
  const std::vector<std::uint8_t> blank(640 * 480, 90);
  TrackInput in;
  in.image = ConstImageU8(blank.data(), 640, 480);
  TrackOutput out;
  double previous_std = 0;
  bool grew = true;
  int frame = 1;
  for (; frame < 2000; ++frame) {
    in.t_us = std::int64_t(frame) * 33333;
    REQUIRE(ok(tracker.track(in, &out)));
    if (out.status != TrackStatus::kPredicted) break;
    const double std_now = std::sqrt(out.covariance.bottomRightCorner<3, 3>().trace());
    grew = grew && std_now > previous_std;
    previous_std = std_now;
  }
  CHECK(grew);
  CHECK(out.status == TrackStatus::kLost);
  CHECK(frame > 2);
}

TEST_CASE("a tracker without a start pose reports init and touches nothing") {
  TrackerFixture fx;
  Tracker& tracker = fx.tracker;
  const std::vector<std::uint8_t> blank(640 * 480, 0);
  TrackInput in;
  in.image = ConstImageU8(blank.data(), 640, 480);
  TrackOutput out;
  REQUIRE(ok(tracker.track(in, &out)));
  CHECK(out.status == TrackStatus::kInit);
  in.image = ConstImageU8(blank.data(), 320, 240);  // another size than init() was given
  CHECK(tracker.track(in, &out) != Status::kOk);
}

namespace {
// Frame 5 of the arc at a sixth of its contrast (Canny's hysteresis finds no seed on the box
// edges any more), tracked from 1 cm and 0.2 degrees off its true pose.
TrackOutput lowContrastFrame(bool guided, double* position_error_m, std::size_t* allocations) {
  TrackerConfig config;
  config.guided_search = guided;
  config.hypotheses.enabled = false;
  TrackerFixture fx(config);
  Renderer renderer(fx.scene);
  std::vector<std::uint8_t> image = renderer.render(truthAt(5));
  for (std::uint8_t& p : image) p = std::uint8_t(128 + (int(p) - 128) / 6);
  const Pose start = Pose(expSO3(Eigen::Vector3d(0.002, -0.003, 0.001)), Eigen::Vector3d(0.008, -0.005, 0.004)) * truthAt(5);
  REQUIRE(ok(fx.tracker.start(0, start, startCovariance())));
  TrackInput in;
  in.image = ConstImageU8(image.data(), 640, 480);
  in.t_us = 1;
  TrackOutput out;
  {
    test::AllocationScope scope;
    REQUIRE(ok(fx.tracker.track(in, &out)));
    *allocations = scope.count();
  }
  *position_error_m = positionError(out.candidate, truthAt(5));  // the resection's, before fusion
  return out;
}
}  // namespace

TEST_CASE("the guided edge search finds low-contrast model lines that Canny misses") {
  double plain_m = 0, guided_m = 0;
  std::size_t plain_alloc = 0, guided_alloc = 0;
  const TrackOutput plain = lowContrastFrame(false, &plain_m, &plain_alloc);
  const TrackOutput guided = lowContrastFrame(true, &guided_m, &guided_alloc);
  CHECK(plain.image_segments == 0);
  CHECK(plain.status != TrackStatus::kTracked);
  CHECK(guided.status == TrackStatus::kTracked);
  CHECK(guided.inlier_lines >= 8);
  CHECK(guided_m < 0.02);  // the tolerance of the full-contrast tracking test above, at 7 m
  CHECK(guided_alloc == 0);
}

namespace {
struct MapErrorRun {
  int tracked = 0;
  int inconsistent = 0;        // tracked frames whose error is outside their covariance (6-dof NEES)
  double worst_tracked_m = 0;  // largest position error of a tracked frame
  std::size_t allocations = 0;  // in track() after the first frame (the map term's paths too)
};

// Frames rendered from the exact boxes, tracked on a map whose boxes are 3-4 cm off (2-3 px at
// 7 m), from the true start pose; each tracked pose's error is tested against its covariance.
MapErrorRun trackOnWrongMap(double map_sigma_m, double map_match_sigmas = 0.0) {
  TrackerConfig config;
  config.map_sigma_m = map_sigma_m;
  config.map_match_sigmas = map_match_sigmas;
  TrackerFixture fx(config, twoBoxes({0.04, -0.03, 0.02}, {-0.03, 0.04, -0.03}));
  const io::SceneData exact = twoBoxes();
  Renderer renderer(exact);
  Matrix6d start = startCovariance();
  start.bottomRightCorner<3, 3>().diagonal().array() += map_sigma_m * map_sigma_m;
  REQUIRE(ok(fx.tracker.start(0, truthAt(0), start)));
  MapErrorRun run;
  const double gate = 22.46;  // chi-square, 6 dof, 0.999
  for (int f = 0; f < 12; ++f) {
    const std::vector<std::uint8_t> image = renderer.render(truthAt(f));
    TrackInput in;
    in.image = ConstImageU8(image.data(), 640, 480);
    in.t_us = std::int64_t(f) * 33333;
    TrackOutput out;
    std::size_t allocations = 0;
    {
      test::AllocationScope scope;
      const Status st = fx.tracker.track(in, &out);
      allocations = scope.count();
      REQUIRE(ok(st));
    }
    if (f > 0) run.allocations += allocations;
    if (out.status != TrackStatus::kTracked) continue;
    const Pose truth = truthAt(f);
    Vector6d e;
    e.head<3>() = logSO3(out.camera_T_model.rotation * truth.rotation.transpose());
    e.tail<3>() = out.camera_T_model.translation - truth.translation;
    ++run.tracked;
    run.inconsistent += e.dot(out.covariance.ldlt().solve(e)) > gate ? 1 : 0;
    run.worst_tracked_m = std::max(run.worst_tracked_m, positionError(out.camera_T_model, truth));
  }
  return run;
}
}  // namespace

TEST_CASE("on a map that is off by centimetres, a tracked pose's covariance covers its error") {
  // Without the map error term the covariance is that of the image noise alone (millimetres), and
  // a pose that the wrong map pulled centimetres away is reported as tracked with it.
  const MapErrorRun blind = trackOnWrongMap(0.0);
  CHECK(blind.inconsistent > blind.tracked / 2);
  const MapErrorRun honest = trackOnWrongMap(0.04);
  CHECK(honest.tracked >= 10);
  CHECK(honest.inconsistent == 0);
  // The larger measurement covariance makes the filter lean on its motion model, which costs
  // accuracy while the velocity settles (worst 23 cm here against 10 cm blind); it stays a
  // tracked pose and inside its covariance, never a confident wrong one.
  CHECK(honest.worst_tracked_m < 0.05 * 7.0);
  CHECK(honest.allocations == 0);
  // Matching distances widened by each line's map error (map.match_sigmas, opt-in): the same.
  const MapErrorRun widened = trackOnWrongMap(0.04, 2.0);
  CHECK(widened.tracked >= 10);
  CHECK(widened.inconsistent == 0);
  CHECK(widened.allocations == 0);
}
