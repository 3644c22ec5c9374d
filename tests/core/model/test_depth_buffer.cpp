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

namespace {

// Whether a pixel centre is inside the screen triangle, by the three edge functions; `margin`
// says how close to an edge counts as "on it" (those pixels may go either way).
int insideReference(const Eigen::Vector2d t[3], double x, double y, double margin) {
  const double area = (t[1] - t[0]).x() * (t[2] - t[0]).y() - (t[1] - t[0]).y() * (t[2] - t[0]).x();
  const double sign = area > 0 ? 1.0 : -1.0;
  double min_e = 1e300;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d e = t[(i + 1) % 3] - t[i];
    const double value = sign * (e.x() * (y - t[i].y()) - e.y() * (x - t[i].x())) / e.norm();
    min_e = std::min(min_e, value);
  }
  return min_e > margin ? 1 : (min_e < -margin ? 0 : -1);
}

}  // namespace

TEST_CASE("depth buffer: small and large triangles cover exactly the pixel centres inside them") {
  // Screen triangles of every size, from sub-pixel ones (the pixel-by-pixel path) to ones larger
  // than the buffer (the scanline path), against the edge functions at each pixel centre.
  std::uint32_t seed = 4242;
  auto uniform = [&seed](double lo, double hi) {
    seed = seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * double(seed >> 8) / double(1u << 24);
  };
  int small = 0, large = 0, mismatches = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Buffer b;
    const double size = trial % 2 == 0 ? uniform(0.3, 2.5) : uniform(2.5, 90.0);
    const Eigen::Vector2d centre(uniform(-5, 69), uniform(-5, 53));
    Eigen::Vector2d t[3];
    Eigen::Vector3d p[3];
    for (int i = 0; i < 3; ++i) {
      t[i] = centre + size * Eigen::Vector2d(uniform(-1, 1), uniform(-1, 1));
      const double z = 2.0 + i;  // screen = 50 * X / z + (31.5, 23.5)
      p[i] = Eigen::Vector3d((t[i].x() - 31.5) * z / 50, (t[i].y() - 23.5) * z / 50, z);
    }
    b.buffer.drawTriangle(p, 9, kProjection, 0.01);
    int covered = 0;
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        const int expected = insideReference(t, x, y, 1e-7);
        const bool got = b.buffer.face(x, y) == 9;
        covered += got ? 1 : 0;
        if (expected >= 0 && got != (expected == 1)) ++mismatches;
      }
    }
    (size < 2.5 ? small : large) += covered > 0 ? 1 : 0;
  }
  CHECK(mismatches == 0);
  CHECK(small > 50);  // both paths were exercised with triangles that cover something
  CHECK(large > 150);
}
