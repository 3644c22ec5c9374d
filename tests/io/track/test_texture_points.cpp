// Texture points (KLT on the model faces) on rendered frames of a small textured cube, the
// situation of ViSP's mbt/cube: 8.4 cm at half a metre, nine visible edges.
#include <cmath>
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

constexpr double kSide = 0.084;
constexpr int kW = 640, kH = 480;

io::SceneData texturedCube() {
  io::SceneBuilder b;
  test::addBox(&b, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(kSide), "cube");
  return test::finishZUp(&b);
}

Intrinsics cubeCamera() { return test::pinhole640(550); }  // kW x kH

// Half a metre from the cube's centre, turning around it by 0.6 degree a frame, looking at it.
Pose orbitPose(int frame) {
  const Eigen::Vector3d target(kSide / 2, kSide / 2, kSide / 2);
  const double a = 0.4 + 0.0105 * frame, e = 0.55 + 0.003 * frame;
  const Eigen::Vector3d centre = target + 0.5 * Eigen::Vector3d(std::cos(a) * std::cos(e), std::sin(a) * std::cos(e), std::sin(e));
  return test::lookAtZUp(centre, target);
}

struct CubeRenderer {
  explicit CubeRenderer(const io::SceneData& s, double texture_scale_m = 0.003) : scene(s) {
    config.intrinsics = cubeCamera();
    config.supersample = 2;
    memory.resize(Rasterizer::arenaBytes(config));
    Arena arena(memory.data(), memory.size());
    REQUIRE(ok(raster.init(config, arena)));
    Material m;
    m.albedo = 150;
    m.texture = TextureKind::kNoise;
    m.contrast = 90;
    m.scale_m = texture_scale_m;
    m.seed = 7;
    materials.push_back(m);
    material_index.assign(scene.triangles.size(), 0);
  }
  std::vector<std::uint8_t> render(const Pose& camera_T_model) {
    std::vector<std::uint8_t> image(std::size_t(kW) * kH);
    MaterialView mv{Span<const std::uint16_t>(material_index.data(), material_index.size()),
                    Span<const Material>(materials.data(), materials.size())};
    Lighting light;
    light.sky = 120;
    REQUIRE(ok(raster.render(scene.view().mesh(), mv, camera_T_model, light, ImageU8(image.data(), kW, kH))));
    return image;
  }
  const io::SceneData& scene;
  RasterConfig config;
  std::vector<std::uint8_t> memory;
  Rasterizer raster;
  std::vector<std::uint16_t> material_index;
  std::vector<Material> materials;
};

// The tracker with texture points on, default settings otherwise, on cubeCamera().
struct TexturedTracker {
  explicit TexturedTracker(const io::SceneData& scene, bool klt = true,
                           int max_lines = TrackerConfig().texture_max_lines) {
    config.texture.enabled = klt;
    config.texture_max_lines = max_lines;
    const Camera camera(cubeCamera());
    memory.resize(Tracker::arenaBytes(config, camera.intrinsics()));
    Arena arena(memory.data(), memory.size());
    REQUIRE(ok(tracker.init(config, camera, scene.view(), arena)));
  }
  TrackerConfig config;
  std::vector<std::uint8_t> memory;
  Tracker tracker;
};

Matrix6d startCovariance() {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << 1e-4, 1e-4, 1e-4, 2.5e-5, 2.5e-5, 2.5e-5;
  return c;
}

}  // namespace

TEST_CASE("texture points are lifted onto their faces and reproject exactly at the selection pose") {
  const io::SceneData scene = texturedCube();
  CubeRenderer renderer(scene);
  const Camera camera(cubeCamera());
  TexturePointsConfig config;
  config.enabled = true;
  VisibleLinesConfig visible_config;
  std::vector<std::uint8_t> memory(TexturePoints::arenaBytes(config, camera.intrinsics(), visible_config) +
                                   VisibleLines::arenaBytes(camera.intrinsics(), visible_config));
  Arena arena(memory.data(), memory.size());
  TexturePoints texture;
  VisibleLines visible;
  REQUIRE(ok(texture.init(config, camera, visible_config, arena)));
  REQUIRE(ok(visible.init(camera, visible_config, &arena)));
  std::vector<VisibleSegment> segments(256);
  ExternalVector<VisibleSegment> out;
  out.bind(Span<VisibleSegment>(segments.data(), segments.size()));

  const Pose pose = orbitPose(0);
  const std::vector<std::uint8_t> image = renderer.render(pose);
  REQUIRE(ok(visible.compute(scene.view(), pose, &out)));
  std::size_t allocations = 0;
  int added = 0;
  {
    test::AllocationScope scope;
    texture.track(ConstImageU8(image.data(), kW, kH), pose, true, visible, scene.view());  // first frame: nothing
    added = texture.select(pose, visible, scene.view());
    allocations = scope.count();
  }
  CHECK(allocations == 0);
  CHECK(added >= 40);
  CHECK(added == int(texture.points().size()));
  for (const TexturePoint& p : texture.points()) {
    Eigen::Vector2d uv;
    REQUIRE(camera.project(pose.apply(p.p_model), &uv));
    CHECK((uv - p.uv).norm() < 1e-9);
    const Face& f = scene.faces[p.face];
    CHECK(std::abs(f.normal.dot(p.p_model) - f.offset) < 1e-12);
    // Inside the cube's face, away from its edges (edge_margin_px = 6 is about 5 mm here).
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(f.normal[axis]) > 0.5) continue;
      CHECK(p.p_model[axis] > 0.002);
      CHECK(p.p_model[axis] < kSide - 0.002);
    }
  }
  // A second selection adds points only in cells no live point holds.
  CHECK(texture.select(pose, visible, scene.view()) <= int(texture.points().size()) / 4);
  // The next frame: every point is followed (the true pose as the prediction) and fits it.
  const Pose next = orbitPose(1);
  const std::vector<std::uint8_t> image1 = renderer.render(next);
  REQUIRE(ok(visible.compute(scene.view(), next, &out)));
  const std::size_t before = texture.points().size();
  int dropped = 0;
  {
    test::AllocationScope scope;
    texture.track(ConstImageU8(image1.data(), kW, kH), next, true, visible, scene.view());
    dropped = texture.prune(next);
    allocations = scope.count();
  }
  CHECK(allocations == 0);
  CHECK(dropped == 0);
  CHECK(texture.points().size() >= before * 9 / 10);
  double worst_px = 0;
  for (const TexturePoint& p : texture.points()) {
    Eigen::Vector2d uv;
    REQUIRE(camera.project(next.apply(p.p_model), &uv));
    worst_px = std::max(worst_px, (uv - p.uv).norm());
  }
  MESSAGE("texture points after one frame: " << texture.points().size() << " of " << before << ", worst " << worst_px << " px");
  CHECK(worst_px < 0.5);
}

TEST_CASE("the tracker with texture points follows a textured cube, without allocating per frame") {
  const io::SceneData scene = texturedCube();
  CubeRenderer renderer(scene);
  TexturedTracker klt(scene);
  Tracker& tracker = klt.tracker;
  const Pose start = Pose(expSO3(Eigen::Vector3d(0.002, -0.002, 0.001)), Eigen::Vector3d(0.002, -0.001, 0.002)) * orbitPose(0);
  REQUIRE(ok(tracker.start(0, start, startCovariance())));
  int tracked = 0, with_points = 0;
  double worst_pos_m = 0, worst_rot_deg = 0;
  std::size_t allocations_after_first = 0;
  for (int f = 0; f < 25; ++f) {
    const std::vector<std::uint8_t> image = renderer.render(orbitPose(f));
    TrackOutput out;
    const std::size_t allocations = test::trackCounted(&tracker, image.data(), kW, kH, f, &out);
    if (f > 0) allocations_after_first += allocations;
    tracked += out.status == TrackStatus::kTracked ? 1 : 0;
    with_points += out.texture_points >= 30 ? 1 : 0;
    if (f > 2) {
      worst_pos_m = std::max(worst_pos_m, positionError(out.camera_T_model, orbitPose(f)));
      worst_rot_deg = std::max(worst_rot_deg, rotationErrorRad(out.camera_T_model, orbitPose(f)) * 180 / 3.14159265);
    }
  }
  MESSAGE("textured cube: worst " << worst_pos_m * 1000 << " mm, " << worst_rot_deg << " deg");
  CHECK(tracked == 25);
  CHECK(with_points >= 23);  // every frame after the first selection
  CHECK(worst_pos_m < 0.003);  // the start is 3 mm off; the points are lifted at the first pose
  CHECK(worst_rot_deg < 0.3);
  CHECK(allocations_after_first == 0);
}

// Two textured buildings at 35-50 m, a camera flying past at 7.5 m/s (the campus flight's speed,
// 25 cm a frame) with its attitude fixed. The start pose is exact but says nothing of the velocity:
// with a start velocity std of 1 m/s the filter's prediction for frame 1 admits ~3 cm of motion,
// and the joint line+point pose (a few cm std at this range) 25 cm away fell outside its gate; the
// track never recovered (campus, exact map, KLT on: 48 tracked, 1 lost). The velocity is unknown
// until two poses were tracked.
namespace {

io::SceneData twoBuildings() {
  io::SceneBuilder b;
  test::addBox(&b, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 10, 9), "a");
  test::addBox(&b, Eigen::Vector3d(18, 4, 0), Eigen::Vector3d(28, 16, 14), "b");
  return test::finishZUp(&b);
}

// Flying past twoBuildings() at 7.5 m/s, 35-50 m away, the attitude fixed.
Pose flybyPose(int frame) {
  const Eigen::Vector3d velocity_mps(7.5, 0, 0), start(-12, -32, 14), target(14, 8, 5);
  return Pose(test::lookAtZUp(start, target).rotation, Eigen::Vector3d::Zero()) *
         Pose(Eigen::Matrix3d::Identity(), -(start + velocity_mps * (frame / 30.0)));
}

}  // namespace

TEST_CASE("the tracker with texture points starts on a fast flight (the start velocity is unknown)") {
  const io::SceneData scene = twoBuildings();
  CubeRenderer renderer(scene, 0.25);
  // Points on every frame (by default 10 lines or more make them dormant, as here: 11-14 lines).
  TexturedTracker klt(scene, true, 1000);
  Tracker& tracker = klt.tracker;
  const auto truth = flybyPose;
  REQUIRE(ok(tracker.start(0, truth(0), startCovariance(klt.config, truth(0)))));
  int tracked = 0;
  double worst_m = 0;
  for (int f = 0; f < 12; ++f) {
    const std::vector<std::uint8_t> image = renderer.render(truth(f));
    TrackOutput out;
    CHECK(test::trackCounted(&tracker, image.data(), kW, kH, f, &out) == 0);
    INFO("frame " << f << ": " << std::string(trackStatusName(out.status)) << ", gate " << out.mahalanobis_ratio
                  << ", " << out.texture_points << " points, " << out.inlier_lines << " lines");
    CHECK(out.status == TrackStatus::kTracked);
    tracked += out.status == TrackStatus::kTracked ? 1 : 0;
    worst_m = std::max(worst_m, positionError(out.camera_T_model, truth(f)));
  }
  MESSAGE("fast flight start: " << tracked << "/12 tracked, worst " << worst_m * 1000 << " mm");
  // Frame 0's line-only pose is ~15 cm off at this range (its std says 15 cm) and the points are
  // lifted at it, so the track keeps ~10 cm: what matters here is that no frame is refused.
  CHECK(worst_m < 0.2);
}

// Where the lines determine the pose (klt.max_lines distinct lines or more), no point is followed
// and the pyramids are not built: the track is the edge-only one, to the bit.
TEST_CASE("texture points stay dormant while the lines alone determine the pose") {
  const io::SceneData scene = twoBuildings();
  CubeRenderer renderer(scene, 0.25);
  TexturedTracker with_klt(scene), edges_only(scene, false);
  REQUIRE(ok(with_klt.tracker.start(0, flybyPose(0), startCovariance(with_klt.config, flybyPose(0)))));
  REQUIRE(ok(edges_only.tracker.start(0, flybyPose(0), startCovariance(edges_only.config, flybyPose(0)))));
  int with_points = 0, same = 0, lines_min = 1000;
  for (int f = 0; f < 8; ++f) {
    const std::vector<std::uint8_t> image = renderer.render(flybyPose(f));
    TrackOutput a, b;
    CHECK(test::trackCounted(&with_klt.tracker, image.data(), kW, kH, f, &a) == 0);
    CHECK(test::trackCounted(&edges_only.tracker, image.data(), kW, kH, f, &b) == 0);
    with_points += a.texture_points + a.texture_added > 0 ? 1 : 0;
    same += a.status == b.status && a.camera_T_model.translation == b.camera_T_model.translation &&
                    a.camera_T_model.rotation == b.camera_T_model.rotation
                ? 1
                : 0;
    lines_min = std::min(lines_min, a.inlier_lines);
  }
  CHECK(lines_min >= with_klt.config.texture_max_lines);
  CHECK(with_points == 0);
  CHECK(same == 8);
}
