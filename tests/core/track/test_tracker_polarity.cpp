// The tracker with the nearest-edge filter and edge polarity on, on frames of a box rendered by
// the simulator's rasterizer: every frame tracked, no allocation per frame, and the signs the
// model edges learned are the contrast signs the rendered image shows.
#include <cmath>
#include <vector>

#include "../model/scene_fixture.hpp"
#include "alloc_counter.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "mapfix/track/tracker.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

// camera_T_model of a camera at `eye` looking at `target`, model z up (camera x right, y down).
Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return Pose(r, -r * eye);
}

Pose truthAt(int frame) {
  return lookAt(Eigen::Vector3d(2.0 + 0.01 * frame, -1.6 + 0.006 * frame, 1.6), Eigen::Vector3d(0, 0, 0.5));
}

struct BoxFrames {
  test::TestScene scene;
  Camera camera = test::vgaCamera();
  std::vector<std::uint8_t> raster_memory;
  Arena raster_arena;
  Rasterizer raster;
  std::vector<std::uint16_t> triangle_material;
  Material material;
  std::vector<std::uint8_t> image = std::vector<std::uint8_t>(640 * 480);

  BoxFrames() {
    scene.box(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 1.0));
    scene.deriveEdges(Eigen::Vector3d::UnitZ());
    triangle_material.assign(scene.triangles.size(), 0);
    RasterConfig rc;
    rc.intrinsics = camera.intrinsics();
    rc.supersample = 2;
    raster_memory.resize(Rasterizer::arenaBytes(rc));
    raster_arena = Arena(raster_memory.data(), raster_memory.size());
    REQUIRE(ok(raster.init(rc, raster_arena)));
  }
  ConstImageU8 render(const Pose& camera_T_model) {
    const MaterialView mv{Span<const std::uint16_t>(triangle_material), Span<const Material>(&material, 1)};
    REQUIRE(ok(
        raster.render(scene.view().mesh(), mv, camera_T_model, Lighting(), ImageU8(image.data(), 640, 480))));
    return ConstImageU8(image.data(), 640, 480);
  }
};

}  // namespace

TEST_CASE(
    "with the clutter filters on, the tracker learns each box edge's contrast sign, without allocating per "
    "frame") {
  BoxFrames frames;
  TrackerConfig config;
  config.match_nearest_edge_px = 3.0;
  config.polarity.enabled = true;
  config.texture.enabled = false;
  std::vector<std::uint8_t> memory(Tracker::arenaBytes(config, frames.camera.intrinsics()));
  Arena arena(memory.data(), memory.size());
  Tracker tracker;
  REQUIRE(ok(tracker.init(config, frames.camera, frames.scene.view(), arena)));
  REQUIRE(ok(tracker.start(0, truthAt(0), startCovariance(config, truthAt(0)))));
  int tracked = 0;
  std::size_t allocations = 0;
  double worst_m = 0.0;
  ConstImageU8 last;
  for (int f = 0; f < 12; ++f) {
    TrackInput in;
    in.image = frames.render(truthAt(f));
    in.t_us = std::int64_t(f) * 33333;
    TrackOutput out;
    std::size_t count = 0;
    {
      test::AllocationScope scope;
      const Status s = tracker.track(in, &out);
      count = scope.count();
      REQUIRE(ok(s));
    }
    if (f > 0) allocations += count;
    tracked += out.status == TrackStatus::kTracked ? 1 : 0;
    const Eigen::Vector3d c = truthAt(f).inverse().translation, ce = out.camera_T_model.inverse().translation;
    worst_m = std::max(worst_m, (c - ce).norm());
    last = in.image;
  }
  CHECK(tracked == 12);
  CHECK(allocations == 0);
  CHECK(worst_m < 0.01);
  // Each visible edge's learned sign against the sign its projection at the truth shows in the
  // last image (along the edge's own direction p_model[0] -> p_model[1]).
  const Pose truth = truthAt(11);
  int agree = 0, disagree = 0;
  for (const ModelEdge& e : frames.scene.edges) {
    Segment2 s;
    if (!frames.camera.project(truth.apply(e.p_model[0]), &s.a, 0.01) ||
        !frames.camera.project(truth.apply(e.p_model[1]), &s.b, 0.01) || (s.b - s.a).norm() < 60.0) {
      continue;
    }
    const std::int8_t learned = tracker.learnedPolarity(std::uint32_t(&e - frames.scene.edges.data()));
    const std::int8_t shown = segmentPolarity(last, s, config.polarity);
    if (learned == 0 || shown == 0) continue;
    (learned == shown ? agree : disagree) += 1;
  }
  CHECK(agree >= 6);
  CHECK(disagree == 0);
}
