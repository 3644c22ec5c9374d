// symmetryPivot: every matched line turned onto every model line proposes a pivot; the proposal
// that lands the most matched lines on model lines wins, the smallest summed miss breaking ties.
// At the caps that is 768 proposals of 768 distances each, per turn.
#include "mapfix/locate/orbit_pivot.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mapfix {
namespace {

struct Plane {  // the horizontal plane's axes: turning about `up` takes e1 to cos e1 + sin e2
  Eigen::Vector3d e1, e2;
  Eigen::Vector2d of(const Eigen::Vector3d& p) const { return {p.dot(e1), p.dot(e2)}; }
};

Plane horizontalPlane(const Eigen::Vector3d& up) {
  const Eigen::Vector3d seed = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (seed - seed.dot(up) * up).normalized();
  return {e1, up.cross(e1)};
}

// `points`' plane coordinates, each within `tolerance` of an earlier one left out, at most `cap`.
int distinct(Span<const Eigen::Vector3d> points, const Plane& plane, double tolerance, int cap,
             Eigen::Vector2d* out) {
  int n = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector2d q = plane.of(p);
    bool seen = false;
    for (int k = 0; k < n && !seen; ++k) seen = (out[k] - q).norm() < tolerance;
    if (!seen && n < cap) out[n++] = q;
  }
  return n;
}

}  // namespace

bool symmetryPivot(Span<const Eigen::Vector3d> points, Span<const Eigen::Vector3d> targets,
                   const Eigen::Vector3d& up, double angle_rad, Eigen::Vector3d* pivot) {
  const Plane plane = horizontalPlane(up);
  double spread = 0, height = 0;
  for (const Eigen::Vector3d& a : points) {
    height += a.dot(up) / double(points.size());
    for (const Eigen::Vector3d& b : points) spread = std::max(spread, (plane.of(a) - plane.of(b)).norm());
  }
  const double tolerance = 0.1 * spread;
  Eigen::Vector2d p[kOrbitPivotMaxLines], t[kOrbitPivotMaxTargets];
  const int n = distinct(points, plane, tolerance, kOrbitPivotMaxLines, p);
  const int m = distinct(targets, plane, tolerance, kOrbitPivotMaxTargets, t);
  Eigen::Matrix2d turn;
  turn << std::cos(angle_rad), -std::sin(angle_rad), std::sin(angle_rad), std::cos(angle_rad);
  const Eigen::Matrix2d fixed = Eigen::Matrix2d::Identity() - turn;  // singular only for a full turn
  if (n < 2 || std::abs(fixed.determinant()) < 1e-9) return false;
  const Eigen::Matrix2d solve = fixed.inverse();
  int best_landed = 1;
  double best_miss = 0;
  Eigen::Vector2d best_centre;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector2d centre = solve * (t[j] - turn * p[i]);  // turns p[i] onto t[j]
      int landed = 0;
      double miss = 0;
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d turned = turn * (p[k] - centre) + centre;
        double nearest = tolerance;
        for (int l = 0; l < m; ++l) nearest = std::min(nearest, (turned - t[l]).norm());
        if (nearest < tolerance) ++landed, miss += nearest;
      }
      if (landed > best_landed || (landed == best_landed && best_landed > 1 && miss < best_miss))
        best_landed = landed, best_miss = miss, best_centre = centre;
    }
  }
  if (best_landed < 2) return false;
  *pivot = best_centre.x() * plane.e1 + best_centre.y() * plane.e2 + height * up;
  return true;
}

}  // namespace mapfix
