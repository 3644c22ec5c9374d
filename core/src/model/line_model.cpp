#include "mapfix/model/line_model.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <utility>

namespace mapfix {

EdgeDirection classifyDirection(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& up,
                                const LineClassConfig& config) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm() * up.norm();
  if (!(len > 0)) return EdgeDirection::kOblique;
  // |cos| of the angle to the up axis: 1 for vertical, 0 for horizontal.
  const double c = std::abs(d.dot(up)) / len;
  if (c >= std::cos(config.tolerance_rad)) return EdgeDirection::kVertical;
  if (c <= std::sin(config.tolerance_rad)) return EdgeDirection::kHorizontal;
  return EdgeDirection::kOblique;
}

LineSide faceSide(EdgeDirection direction, const Eigen::Vector3d& inward, const Eigen::Vector3d& normal,
                  const Eigen::Vector3d& up) {
  if (direction == EdgeDirection::kVertical) {
    // A viewer looking along -normal with up up has its right hand along up x normal
    // (camera x = y x z with y = -up, z = -normal).
    const double s = inward.dot(up.cross(normal));
    if (s > 0) return LineSide::kLeft;  // the face extends to the right: the facade's left border
    if (s < 0) return LineSide::kRight;
    return LineSide::kNone;
  }
  if (direction == EdgeDirection::kHorizontal) {
    const double s = inward.dot(up);
    if (s < 0) return LineSide::kTop;  // the face hangs below the line
    if (s > 0) return LineSide::kBottom;
  }
  return LineSide::kNone;
}

LineSide mergeSides(LineSide a, LineSide b) {
  if (a == LineSide::kNone) return b;
  if (b == LineSide::kNone || a == b) return a;
  return LineSide::kMixed;
}

ModelCorner topCorner(LineSide side) {
  if (side == LineSide::kLeft) return ModelCorner::kTopLeft;
  if (side == LineSide::kRight) return ModelCorner::kTopRight;
  return ModelCorner::kNone;
}

ModelCorner bottomCorner(LineSide side) {
  if (side == LineSide::kLeft) return ModelCorner::kBottomLeft;
  if (side == LineSide::kRight) return ModelCorner::kBottomRight;
  return ModelCorner::kNone;
}

void classifyEdge(ModelEdge* edge, const Eigen::Vector3d& up, const LineClassConfig& config) {
  ModelEdge& e = *edge;
  e.direction = classifyDirection(e.p_model[0], e.p_model[1], up, config);
  if (e.direction == EdgeDirection::kVertical && e.p_model[1].dot(up) > e.p_model[0].dot(up)) {
    std::swap(e.p_model[0], e.p_model[1]);
    std::swap(e.vertex[0], e.vertex[1]);
  }
  e.side = LineSide::kNone;
  for (int i = 0; i < 2; ++i) {
    if (e.face[i] != kNoFace) e.side = mergeSides(e.side, faceSide(e.direction, e.inward[i], e.normal[i], up));
  }
  e.corner[0] = e.corner[1] = ModelCorner::kNone;
  if (e.direction == EdgeDirection::kVertical) {
    e.corner[0] = topCorner(e.side);
    e.corner[1] = bottomCorner(e.side);
  }
}

}  // namespace mapfix
