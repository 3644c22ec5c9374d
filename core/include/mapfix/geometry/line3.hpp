#pragma once
// The seed's 4-parameter 3D line (section 6.5.2.1, eq. 6.3-6.5, after Roberts 1988 / Schenk 2004):
// azimuth alpha and zenith angle theta of the direction d, and the position (Xs, Ys) of the point
// closest to the origin in the plane through the origin perpendicular to d. Points on the line are
// p(t) = R_alpha_theta^T (Xs, Ys, t)^T = p0 + t d, so t is the signed distance from p0 along d.
//
// Uniqueness: d is kept on the hemisphere d_z >= 0 (0 <= theta <= pi/2); a horizontal line keeps
// 0 <= alpha < pi; a vertical line (theta = 0) has no azimuth and uses alpha = 0. Four parameters
// are the line's four degrees of freedom, so alpha is undefined at theta = 0: fine for known model
// lines (they are never estimated here), which is how the resections use them.
#include <Eigen/Core>

#include "mapfix/base/status.hpp"

namespace mapfix {

// Eq. 6.3: rotation about Z by alpha, then about the new Y by theta; maps d onto +Z.
Eigen::Matrix3d lineRotation(double alpha_rad, double theta_rad);

struct Line3 {
  double xs = 0, ys = 0;                // position in the plane perpendicular to d, metres
  double alpha_rad = 0, theta_rad = 0;  // azimuth [0, 2 pi), zenith [0, pi / 2]

  Eigen::Vector3d direction() const;  // unit d, d_z >= 0
  Eigen::Vector3d closestToOrigin() const { return point(0.0); }
  Eigen::Vector3d point(double t) const;                  // eq. 6.5
  double parameterOf(const Eigen::Vector3d& p) const;     // t of p's orthogonal projection (eq. 6.4)
  double distanceTo(const Eigen::Vector3d& p) const;      // orthogonal distance, metres
  bool isFinite() const;

  // The line through a and b; kDegenerate when they (nearly) coincide. *t_a and *t_b (optional)
  // receive the two points' line parameters, so point(*t_a) == a.
  static Result<Line3> fromTwoPoints(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* t_a = nullptr,
                                     double* t_b = nullptr);
  // From a point on the line and a direction of any length and sign; kDegenerate for a zero direction.
  static Result<Line3> fromPointDirection(const Eigen::Vector3d& p, const Eigen::Vector3d& d);
};

// The two points of the line at parameters t0 and t1 (the inverse of fromTwoPoints).
void toTwoPoints(const Line3& line, double t0, double t1, Eigen::Vector3d* a, Eigen::Vector3d* b);

}  // namespace mapfix
