#include "mapfix/locate/query_builder.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix {

Eigen::Matrix3d cameraRLevelFromGravity(const Eigen::Vector3d& gravity_camera) {
  const Eigen::Vector3d down = gravity_camera.normalized();
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d north = (forward - forward.dot(down) * down).normalized();
  const Eigen::Vector3d east = down.cross(north);
  Eigen::Matrix3d camera_R_level;
  camera_R_level.col(0) = north;
  camera_R_level.col(1) = east;
  camera_R_level.col(2) = down;
  return camera_R_level;
}

Eigen::Matrix3d cameraRLevelHeadingFree(const RollPitchYaw& ahrs) {
  RollPitchYaw level = ahrs;
  level.yaw_rad = 0.0;
  return cameraRLevel(level);
}

Status addFrameLines(Span<const LineFeature> features, const Camera& camera,
                     const Eigen::Matrix3d& camera_R_level, std::uint16_t frame, ViewKind kind,
                     double min_length_px, IVector<QueryLine>* out) {
  for (const LineFeature& f : features) {
    if (!isVertical(f.kind) || f.length() < min_length_px) continue;
    QueryLine q;
    q.top_px = f.p0;
    q.bottom_px = f.p1;
    q.top_ray = (camera_R_level.transpose() * camera.unproject(f.p0)).normalized();
    q.bottom_ray = (camera_R_level.transpose() * camera.unproject(f.p1)).normalized();
    if (!inFront(kind, q.top_ray) || !inFront(kind, q.bottom_ray)) continue;
    q.top_view = viewCoordinates(kind, q.top_ray);
    q.bottom_view = viewCoordinates(kind, q.bottom_ray);
    if (kind == ViewKind::kPanorama) {  // keep the line in one piece across azimuth 0
      const double dx = q.bottom_view.x() - q.top_view.x();
      if (dx > 3.14159265358979) q.bottom_view.x() -= kTwoPi;
      if (dx < -3.14159265358979) q.bottom_view.x() += kTwoPi;
    }
    if (q.bottom_view.y() < q.top_view.y()) continue;  // upside down with respect to gravity
    q.frame = frame;
    q.side = f.kind == LineFeatureKind::kLeftVertical ? VlfSide::kLeft : VlfSide::kRight;
    if (!out->push_back(q)) return Status::kCapacityExceeded;
  }
  return Status::kOk;
}

namespace {

bool sameSweepLine(const QueryLine& a, const QueryLine& b, double tolerance_rad) {
  double d = std::fmod(
      std::abs(0.5 * (a.top_view.x() + a.bottom_view.x()) - 0.5 * (b.top_view.x() + b.bottom_view.x())),
      kTwoPi);
  d = std::min(d, kTwoPi - d);
  const double top = std::max(a.top_view.y(), b.top_view.y()),
               bottom = std::min(a.bottom_view.y(), b.bottom_view.y());
  return a.side == b.side && d < tolerance_rad && bottom > top;
}

}  // namespace

void mergeSweepLines(IVector<QueryLine>* lines, double tolerance_rad) {
  for (std::size_t i = 0; i < lines->size(); ++i) {
    for (std::size_t j = lines->size(); j-- > i + 1;) {
      if (!sameSweepLine((*lines)[i], (*lines)[j], tolerance_rad)) continue;
      if ((*lines)[j].length() > (*lines)[i].length()) (*lines)[i] = (*lines)[j];
      lines->eraseUnordered(j);
    }
  }
  std::sort(lines->begin(), lines->end(),
            [](const QueryLine& a, const QueryLine& b) { return a.top_view.x() < b.top_view.x(); });
}

}  // namespace mapfix
