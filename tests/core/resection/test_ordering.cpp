// The seed's Tables 6.2 / 6.5 ordering on one synthetic scene: P2P is more precise than P2L, which
// is more precise than L2L. Same camera, same 4 lines (2 horizontal, 2 vertical) and the same
// 4 image points per line with sigma = 1 px: P2P knows each point's 3D position; P2L knows only its
// line (one unknown t per point); L2L gets each image line through its end points, sigma 1 px at
// the model end points (two residuals per line). Compared: sigma_3D of the camera centre from the
// covariance (a priori variance), exact data, so the figures are deterministic.
#include "mapfix_test.hpp"
#include "scene.hpp"

TEST_CASE("sigma_3D ordering: P2P < P2L < L2L on the same scene") {
  std::mt19937 rng(51);
  mapfix::ResectionOptions o;
  o.a_priori_variance = true;
  alignas(16) static unsigned char memory[16384];
  mapfix::Arena arena(memory, sizeof(memory));
  mapfix::P2pResection p2p;
  mapfix::P2lResection p2l;
  mapfix::L2lResection l2l;
  REQUIRE(p2p.init(64, o) == mapfix::Status::kOk);
  REQUIRE(p2l.init(arena, 64, 16, o) == mapfix::Status::kOk);
  REQUIRE(l2l.init(arena, 16, o) == mapfix::Status::kOk);
  const mapfix::Camera cam(rtest::intrinsics(false));
  int ordered = 0;
  constexpr int kScenes = 50;
  double sum_p2p = 0, sum_p2l = 0, sum_l2l = 0;
  for (int i = 0; i < kScenes; ++i) {
    const mapfix::Pose truth = rtest::randomLinePose(rng, rtest::Block::centre(), 25.0, rtest::Block::kZ);
    const rtest::LineScene s = rtest::lineScene(cam, truth, 4, 4, rng, 0.0);
    std::vector<mapfix::PointObservation> pts;
    for (std::size_t k = 0; k < s.points.size(); ++k) pts.push_back({s.truth[k], s.points[k].uv_px, 1.0});
    const auto a = p2p.solve(cam, pts, truth);
    const auto b = p2l.solve(cam, s.lines, s.points, truth);
    const auto c = l2l.solve(cam, s.image_lines, truth);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    REQUIRE(c.ok());
    sum_p2p += a.std_dev.position_3d_m;
    sum_p2l += b.std_dev.position_3d_m;
    sum_l2l += c.std_dev.position_3d_m;
    if (a.std_dev.position_3d_m < b.std_dev.position_3d_m && b.std_dev.position_3d_m < c.std_dev.position_3d_m) {
      ++ordered;
    }
  }
  MESSAGE("mean sigma_3D: P2P " << sum_p2p / kScenes << " m, P2L " << sum_p2l / kScenes << " m, L2L "
                                << sum_l2l / kScenes << " m; ordered in " << ordered << " of " << kScenes);
  CHECK(ordered == kScenes);
}
