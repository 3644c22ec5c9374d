#include <cmath>
#include <vector>

#include "mapfix/model/depth_buffer.hpp"
#include "mapfix/model/scene.hpp"
#include "mapfix_test.hpp"

namespace {

struct Buffer {
  std::vector<float> depth = std::vector<float>(64 * 48);
  std::vector<std::uint32_t> ids = std::vector<std::uint32_t>(64 * 48);
  mapfix::DepthBuffer buffer;
  Buffer() {
    REQUIRE(buffer.bind(64, 48, mapfix::Span<float>(depth.data(), depth.size()),
                        mapfix::Span<std::uint32_t>(ids.data(), ids.size())) == mapfix::Status::kOk);
  }
};

const mapfix::BufferProjection kProjection{50, 50, 31.5, 23.5};

}  // namespace

TEST_CASE("depth buffer: a triangle stores 1/z and its face where it covers pixel centres") {
  Buffer b;
  const Eigen::Vector3d tri[3] = {{-1, -1, 2}, {1, -1, 2}, {0, 1, 4}};
  b.buffer.drawTriangle(tri, 7, kProjection, 0.01);
  // (0, -0.5, 2.5) is inside: projects to (31.5, 13.5); take the pixel (31, 13) nearby.
  CHECK(b.buffer.face(31, 13) == 7);
  CHECK(b.buffer.inverseDepth(31, 13) > 1 / 4.0f);
  CHECK(b.buffer.inverseDepth(31, 13) < 1 / 2.0f);
  CHECK(b.buffer.face(0, 0) == mapfix::kNoFace);
  CHECK(b.buffer.inverseDepth(0, 0) == 0.0f);
}

TEST_CASE("depth buffer: the nearer of two overlapping triangles wins") {
  Buffer b;
  const Eigen::Vector3d far_tri[3] = {{-5, -5, 10}, {5, -5, 10}, {0, 5, 10}};
  const Eigen::Vector3d near_tri[3] = {{-1, -1, 3}, {1, -1, 3}, {0, 1, 3}};
  b.buffer.drawTriangle(near_tri, 1, kProjection, 0.01);
  b.buffer.drawTriangle(far_tri, 2, kProjection, 0.01);
  CHECK(b.buffer.face(31, 23) == 1);
  CHECK(b.buffer.inverseDepth(31, 23) == doctest::Approx(1 / 3.0));
  b.buffer.clear();
  CHECK(b.buffer.face(31, 23) == mapfix::kNoFace);
}

TEST_CASE("depth buffer: a triangle through the camera plane is cut at the near plane") {
  Buffer b;
  // One vertex behind the camera: its naive projection would flip through the image.
  const Eigen::Vector3d tri[3] = {{-1, 0.5, 2}, {1, 0.5, 2}, {0, 0.5, -2}};
  b.buffer.drawTriangle(tri, 3, kProjection, 0.1);
  int covered = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      if (b.buffer.face(x, y) != 3) continue;
      ++covered;
      CHECK(std::isfinite(b.buffer.inverseDepth(x, y)));
      CHECK(b.buffer.inverseDepth(x, y) <= 1 / 0.1f + 1e-3f);
      CHECK(y >= 23);  // all of it below the horizon (y = 0.5 > 0 is below the optical axis)
    }
  }
  CHECK(covered > 0);
  // Wholly behind: nothing.
  Buffer c;
  const Eigen::Vector3d behind[3] = {{-1, 0, -2}, {1, 0, -2}, {0, 1, -3}};
  c.buffer.drawTriangle(behind, 4, kProjection, 0.1);
  for (std::uint32_t id : c.ids) CHECK(id == mapfix::kNoFace);
}
