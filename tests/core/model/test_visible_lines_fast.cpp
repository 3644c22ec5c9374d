// The speed paths of VisibleLines (vertex cache, back-face culling) against the plain path: for
// closed models seen from outside they must change nothing, to the bit.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"
#include "scene_fixture.hpp"

namespace {

using mapfix::VisibleSegment;
using Vec3 = Eigen::Vector3d;

const Vec3 kUp(0, 0, 1);

struct Lines : mapfix::test::LinesFixture<512> {
  explicit Lines(const mapfix::VisibleLinesConfig& config) : LinesFixture(config, kUp) {}
};

// A box whose faces are n x n grids of quads: many small triangles, as TIN exports have them.
void tessellatedBox(mapfix::test::TestScene* s, const Vec3& lo, const Vec3& hi, int n) {
  const Vec3 size = hi - lo;
  const Vec3 x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  // Origin and two edge vectors per face, u x v outward.
  const Vec3 faces[6][3] = {{lo, x, z},      {lo + x, y, z}, {lo + x + y, -x, z},
                            {lo + y, -y, z}, {lo + z, x, y}, {lo + y, x, -y}};
  for (const auto& f : faces) {
    std::vector<std::uint32_t> v;
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i)
        v.push_back(s->vertex(f[0] + f[1] * (double(i) / n) + f[2] * (double(j) / n)));
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const std::uint32_t v00 = v[std::size_t(j * (n + 1) + i)],
                            v01 = v[std::size_t((j + 1) * (n + 1) + i)];
        s->quad(v00, v00 + 1, v01 + 1, v01);
      }
    }
  }
}

// camera_T_model of a camera at `eye` looking at `target`, z up.
mapfix::Pose lookAt(const Vec3& eye, const Vec3& target) {
  const Vec3 f = (target - eye).normalized();
  const Vec3 r = f.cross(Vec3::UnitZ()).normalized();
  Eigen::Matrix3d rot;
  rot.row(0) = r;
  rot.row(1) = f.cross(r);
  rot.row(2) = f;
  return mapfix::Pose(rot, -rot * eye);
}

// A block of closed buildings that hide each other from most viewpoints; only = -1 for all nine,
// else that one alone.
mapfix::test::TestScene city(int only = -1) {
  mapfix::test::TestScene s;
  for (int i = 0; i < 9; ++i) {
    if (only >= 0 && i != only) continue;
    const int bx = i % 3, by = i / 3;
    const Vec3 lo(bx * 12.0, by * 12.0, 0);
    tessellatedBox(&s, lo, lo + Vec3(8, 8, 6 + 4 * ((bx + 2 * by) % 3)), 4);
  }
  s.deriveEdges(kUp);
  return s;
}

double totalLength(const mapfix::IVector<VisibleSegment>& segments) {
  double sum = 0;
  for (const VisibleSegment& seg : segments) sum += (seg.uv[1] - seg.uv[0]).norm();
  return sum;
}

std::vector<mapfix::Pose> poses() {
  return {lookAt(Vec3(-20, -15, 18), Vec3(15, 15, 0)), lookAt(Vec3(50, -10, 8), Vec3(10, 15, 4)),
          lookAt(Vec3(15, -3, 3), Vec3(15, 15, 3)),    // close: the first buildings cross the frustum
          lookAt(Vec3(4, -0.5, 3), Vec3(4, 10, 3)),    // 0.5 m from a wall: side walls cross the near plane
          lookAt(Vec3(10, 10, 60), Vec3(14, 14, 0))};  // from above
}

bool identical(const mapfix::IVector<VisibleSegment>& a, const mapfix::IVector<VisibleSegment>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].edge != b[i].edge || a[i].uv[0] != b[i].uv[0] || a[i].uv[1] != b[i].uv[1] ||
        a[i].p_model[0] != b[i].p_model[0] || a[i].side != b[i].side) {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("visible lines: the vertex cache and back-face culling leave a closed model's output unchanged") {
  const mapfix::test::TestScene s = city();
  REQUIRE(s.triangles.size() == 9 * 6 * 32);
  mapfix::VisibleLinesConfig plain_config;
  plain_config.max_cached_vertices = 0;  // the per-triangle path
  mapfix::VisibleLinesConfig cached_config;
  cached_config.max_cached_vertices = s.vertices.size();
  mapfix::VisibleLinesConfig culled_config = cached_config;
  culled_config.cull_back_faces = true;
  mapfix::VisibleLinesConfig culled_only = plain_config;
  culled_only.cull_back_faces = true;
  Lines plain(plain_config), cached(cached_config), culled(culled_config), culled_uncached(culled_only);
  std::size_t total = 0;
  for (const mapfix::Pose& pose : poses()) {
    REQUIRE(plain.lines.compute(s.view(), pose, &plain.out) == mapfix::Status::kOk);
    REQUIRE(cached.lines.compute(s.view(), pose, &cached.out) == mapfix::Status::kOk);
    REQUIRE(culled.lines.compute(s.view(), pose, &culled.out) == mapfix::Status::kOk);
    REQUIRE(culled_uncached.lines.compute(s.view(), pose, &culled_uncached.out) == mapfix::Status::kOk);
    CHECK(identical(plain.out, cached.out));
    CHECK(identical(plain.out, culled.out));
    CHECK(identical(plain.out, culled_uncached.out));
    total += plain.out.size();
  }
  CHECK(total > 100);
  // The comparison means something only if the buildings hide each other: from the first two
  // viewpoints the nine together show much less line length than each one alone.
  for (int p = 0; p < 2; ++p) {
    double alone = 0;
    for (int i = 0; i < 9; ++i) {
      REQUIRE(plain.lines.compute(city(i).view(), poses()[std::size_t(p)], &plain.out) ==
              mapfix::Status::kOk);
      alone += totalLength(plain.out);
    }
    REQUIRE(plain.lines.compute(s.view(), poses()[std::size_t(p)], &plain.out) == mapfix::Status::kOk);
    CHECK(totalLength(plain.out) < 0.9 * alone);
  }
}

TEST_CASE("visible lines: a scene larger than the vertex cache takes the per-triangle path") {
  const mapfix::test::TestScene s = city();
  mapfix::VisibleLinesConfig small_cache;
  small_cache.max_cached_vertices = s.vertices.size() - 1;
  mapfix::VisibleLinesConfig no_cache;
  no_cache.max_cached_vertices = 0;
  Lines plain(no_cache), cached(small_cache);
  const mapfix::Pose pose = poses()[0];
  REQUIRE(plain.lines.compute(s.view(), pose, &plain.out) == mapfix::Status::kOk);
  REQUIRE(cached.lines.compute(s.view(), pose, &cached.out) == mapfix::Status::kOk);
  CHECK(plain.out.size() > 20);
  CHECK(identical(plain.out, cached.out));
}

TEST_CASE("visible lines: back-face culling lets an open model's back face stop hiding (why it is opt-in)") {
  // One wall facing away from the camera (normal +z, camera at the origin looking along +z),
  // in front of a free segment: the plain path hides the segment behind it, culling does not.
  mapfix::test::TestScene s;
  const auto a = s.vertex(Vec3(-2, -1.5, 5)), b = s.vertex(Vec3(2, -1.5, 5));
  const auto c = s.vertex(Vec3(2, 1.5, 5)), d = s.vertex(Vec3(-2, 1.5, 5));
  s.quad(a, b, c, d);
  REQUIRE(s.faces[0].normal.z() > 0.99);
  s.freeSegment(Vec3(-0.5, 0, 8), Vec3(0.5, 0, 8));
  mapfix::VisibleLinesConfig config;
  Lines plain(config);
  config.cull_back_faces = true;
  Lines culled(config);
  REQUIRE(plain.lines.compute(s.view(), mapfix::Pose::identity(), &plain.out) == mapfix::Status::kOk);
  REQUIRE(culled.lines.compute(s.view(), mapfix::Pose::identity(), &culled.out) == mapfix::Status::kOk);
  CHECK(plain.out.size() == 0);
  REQUIRE(culled.out.size() == 1);
  CHECK(culled.out[0].edge == 0);
}

TEST_CASE("visible lines: compute() with the vertex cache and culling allocates nothing") {
  const mapfix::test::TestScene s = city();
  mapfix::VisibleLinesConfig config;
  config.max_cached_vertices = s.vertices.size();
  config.cull_back_faces = true;
  Lines lines(config);
  const mapfix::SceneView view = s.view();
  const mapfix::Pose pose = poses()[1];
  std::size_t allocations = 0;
  mapfix::Status status;
  {
    mapfix::test::AllocationScope scope;
    status = lines.lines.compute(view, pose, &lines.out);
    status = lines.lines.compute(view, pose, &lines.out);
    allocations = scope.count();
  }
  CHECK(status == mapfix::Status::kOk);
  CHECK(allocations == 0);
  CHECK(lines.out.size() > 10);
}
