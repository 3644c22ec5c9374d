// ResectionMemo (the best's resection the rival checks solved, reused by finishSingle): found for
// its exact input only. Session 11 keyed it on the point count; another point set of that count,
// or the same points from another start, must be solved again.
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/locate/resection_memo.hpp"
#include "mapfix_test.hpp"

namespace mapfix {
namespace {

std::vector<PointObservation> somePoints() {
  std::vector<PointObservation> points;
  for (int i = 0; i < 6; ++i)
    points.push_back(
        PointObservation{Eigen::Vector3d(i, 2.0 * i, 10.0 + i), Eigen::Vector2d(100.0 + i, 50.0 - i), 1.5});
  return points;
}

ResectionResult someResult() {
  ResectionResult r;
  r.camera_T_model.translation = Eigen::Vector3d(0.1, -0.2, 3.0);
  r.summary.sigma0_sq = 0.7;
  return r;
}

}  // namespace

TEST_CASE(
    "ResectionMemo: the remembered resection for the same points and start, nothing for another input") {
  std::vector<PointObservation> storage(8);
  ResectionMemo memo;
  memo.bind(Span<PointObservation>(storage.data(), storage.size()));
  const std::vector<PointObservation> points = somePoints();
  const Span<const PointObservation> all(points.data(), points.size());
  Pose initial;
  initial.translation = Eigen::Vector3d(0.0, 0.0, 3.0);
  CHECK(memo.find(all, initial) == nullptr);  // nothing stored yet
  memo.store(all, initial, someResult());

  std::vector<PointObservation> other = points;  // copies below reuse its storage
  test::AllocationScope scope;
  const ResectionResult* found = memo.find(all, initial);
  REQUIRE(found != nullptr);
  CHECK(found->camera_T_model.translation == someResult().camera_T_model.translation);
  CHECK(found->summary.sigma0_sq == 0.7);

  // The same count, one other point (a point of another line end): solved again.
  other[3].uv_px.x() += 1e-9;
  CHECK(memo.find(Span<const PointObservation>(other.data(), other.size()), initial) == nullptr);
  other = points;
  other[5].p_model.z() = 11.0;
  CHECK(memo.find(Span<const PointObservation>(other.data(), other.size()), initial) == nullptr);
  other = points;
  other[0].sigma_px = 2.0;
  CHECK(memo.find(Span<const PointObservation>(other.data(), other.size()), initial) == nullptr);
  // The same points in another order, fewer points, another start.
  other = points;
  std::swap(other[1], other[2]);
  CHECK(memo.find(Span<const PointObservation>(other.data(), other.size()), initial) == nullptr);
  CHECK(memo.find(Span<const PointObservation>(points.data(), 5), initial) == nullptr);
  Pose moved = initial;
  moved.translation.x() = 1e-12;
  CHECK(memo.find(all, moved) == nullptr);
  CHECK(scope.count() == 0);

  memo.clear();
  CHECK(memo.find(all, initial) == nullptr);
}

TEST_CASE("ResectionMemo: more points than its storage are not remembered") {
  std::vector<PointObservation> storage(4);
  ResectionMemo memo;
  memo.bind(Span<PointObservation>(storage.data(), storage.size()));
  const std::vector<PointObservation> points = somePoints();
  const Span<const PointObservation> all(points.data(), points.size());
  memo.store(all, Pose(), someResult());
  CHECK(memo.find(all, Pose()) == nullptr);
  memo.store(Span<const PointObservation>(points.data(), 4), Pose(), someResult());
  CHECK(memo.find(Span<const PointObservation>(points.data(), 4), Pose()) != nullptr);
  ResectionMemo unbound;  // no storage (no rival check configured): never remembers
  unbound.store(Span<const PointObservation>(points.data(), 4), Pose(), someResult());
  CHECK(unbound.find(Span<const PointObservation>(points.data(), 4), Pose()) == nullptr);
}

}  // namespace mapfix
