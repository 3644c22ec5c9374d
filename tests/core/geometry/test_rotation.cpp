#include <algorithm>

#include "geometry_test_util.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using mapfix::test::kDeg;
using mapfix::test::kPi;
using mapfix::test::maxAbsDiff;

namespace {
constexpr int kSamples = 3000;

// Unit quaternions q and -q are the same rotation.
double quaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}
}  // namespace

TEST_CASE("the seed's elementary matrices are frame rotations: transposes of expSO3 about the axis") {
  for (double a : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
    CHECK(maxAbsDiff(frameRotX(a), expSO3(a * Eigen::Vector3d::UnitX()).transpose()) < 1e-15);
    CHECK(maxAbsDiff(frameRotY(a), expSO3(a * Eigen::Vector3d::UnitY()).transpose()) < 1e-15);
    CHECK(maxAbsDiff(frameRotZ(a), expSO3(a * Eigen::Vector3d::UnitZ()).transpose()) < 1e-15);
  }
}

TEST_CASE("roll-pitch-yaw matches the seed's expanded eq. 2.9") {
  const double r = 0.3, p = -0.4, y = 2.1;
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p), cy = std::cos(y),
               sy = std::sin(y);
  Eigen::Matrix3d eq29;
  eq29 << cp * cy, cp * sy, -sp, sr * sp * cy - cr * sy, sr * sp * sy + cr * cy, sr * cp,
      cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cr * cp;
  CHECK(maxAbsDiff(rotationFromRollPitchYaw({r, p, y}), eq29) < 1e-15);
}

TEST_CASE("omega-phi-kappa matches the seed's expanded eq. 2.12") {
  const double w = -0.2, p = 0.5, k = -1.3;
  const double cw = std::cos(w), sw = std::sin(w), cp = std::cos(p), sp = std::sin(p), ck = std::cos(k),
               sk = std::sin(k);
  Eigen::Matrix3d eq212;
  eq212 << cp * ck, sw * sp * ck + cw * sk, -cw * sp * ck + sw * sk, -cp * sk, -sw * sp * sk + cw * ck,
      cw * sp * sk + sw * ck, sp, -sw * cp, cw * cp;
  CHECK(maxAbsDiff(rotationFromOmegaPhiKappa({w, p, k}), eq212) < 1e-15);
}

TEST_CASE("Euler angles round-trip, matrices even at gimbal lock") {
  mapfix::test::Rng rng(11);
  double worst_rpy_m = 0, worst_opk_m = 0, worst_angle = 0;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d e = rng.eulerAngles(i, i % 8 < 4 ? 1e-7 : 0.0);
    const Eigen::Matrix3d r1 = rotationFromRollPitchYaw({e(0), e(1), e(2)});
    const RollPitchYaw rpy = rollPitchYawFromRotation(r1);
    worst_rpy_m = std::max(worst_rpy_m, maxAbsDiff(rotationFromRollPitchYaw(rpy), r1));
    const Eigen::Matrix3d r2 = rotationFromOmegaPhiKappa({e(0), e(1), e(2)});
    const OmegaPhiKappa opk = omegaPhiKappaFromRotation(r2);
    worst_opk_m = std::max(worst_opk_m, maxAbsDiff(rotationFromOmegaPhiKappa(opk), r2));
    if (i % 2 == 0) {
      const Eigen::Vector3d back_rpy(rpy.roll_rad, rpy.pitch_rad, rpy.yaw_rad);
      const Eigen::Vector3d back_opk(opk.omega_rad, opk.phi_rad, opk.kappa_rad);
      worst_angle =
          std::max({worst_angle, (back_rpy - e).cwiseAbs().maxCoeff(), (back_opk - e).cwiseAbs().maxCoeff()});
    }
  }
  CHECK(worst_rpy_m < 1e-14);
  CHECK(worst_opk_m < 1e-14);
  CHECK(worst_angle < 1e-8);
}

TEST_CASE("Euler angles of arbitrary rotations land in their documented ranges") {
  mapfix::test::Rng rng(12);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = rng.rotation();
    const RollPitchYaw a = rollPitchYawFromRotation(r);
    const OmegaPhiKappa b = omegaPhiKappaFromRotation(r);
    CHECK(std::abs(a.pitch_rad) <= kPi / 2 + 1e-15);
    CHECK(std::abs(b.phi_rad) <= kPi / 2 + 1e-15);
    CHECK(maxAbsDiff(rotationFromRollPitchYaw(a), r) < 1e-14);
    CHECK(maxAbsDiff(rotationFromOmegaPhiKappa(b), r) < 1e-14);
  }
}

TEST_CASE("exact gimbal lock: pitch +-90 deg gives a consistent decomposition") {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    const Eigen::Matrix3d r = rotationFromRollPitchYaw({0.4, pitch, 1.1});
    const RollPitchYaw a = rollPitchYawFromRotation(r);
    CHECK(a.pitch_rad == doctest::Approx(pitch));
    CHECK(maxAbsDiff(rotationFromRollPitchYaw(a), r) < 1e-14);
  }
}

TEST_CASE("quaternions: matrix, component orders and rotation vectors round-trip both ways") {
  mapfix::test::Rng rng(13);
  double worst_m = 0, worst_q = 0, worst_v = 0;
  for (int i = 0; i < kSamples; ++i) {
    // Every third sample sits within 1e-9 rad of pi, where q.w ~ 0 and log needs its special case.
    const double angle = i % 3 == 0 ? kPi - rng.uniform(0, 1e-9) : rng.uniform(0, kPi);
    const Eigen::Vector3d v = angle * rng.unitVector();
    const Eigen::Matrix3d r = expSO3(v);
    const Eigen::Quaterniond q = quaternionFromRotation(r);
    CHECK(q.w() >= 0);
    worst_m = std::max(worst_m, maxAbsDiff(rotationFromQuaternion(q), r));
    worst_q = std::max(worst_q, quaternionDistance(quaternionFromRotationVector(v), q));
    worst_q = std::max(worst_q, quaternionDistance(quaternionFromWxyz(quaternionToWxyz(q)), q));
    worst_q = std::max(worst_q, quaternionDistance(quaternionFromXyzw(quaternionToXyzw(q)), q));
    worst_q = std::max(worst_q, quaternionDistance(quaternionFromRotation(rotationFromQuaternion(q)), q));
    worst_m = std::max(worst_m, maxAbsDiff(expSO3(rotationVectorFromQuaternion(q)), r));
    worst_v = std::max(worst_v, angleBetween(expSO3(logSO3(r)), r));
  }
  CHECK(worst_m < 1e-14);
  CHECK(worst_q < 1e-14);
  CHECK(worst_v < 1e-12);
}

TEST_CASE("component orders are what their names say") {
  const Eigen::Quaterniond q(0.5, -0.5, 0.5, 0.5);  // w, x, y, z
  CHECK(quaternionToWxyz(q) == Eigen::Vector4d(0.5, -0.5, 0.5, 0.5));
  CHECK(quaternionToXyzw(q) == Eigen::Vector4d(-0.5, 0.5, 0.5, 0.5));
  CHECK(quaternionFromXyzw(Eigen::Vector4d(1, 2, 3, 4)).w() == 4.0);
  CHECK(quaternionFromWxyz(Eigen::Vector4d(1, 2, 3, 4)).w() == 1.0);
  // A quarter turn about z: active rotation taking x to y.
  const Eigen::Quaterniond qz = quaternionFromRotationVector({0, 0, kPi / 2});
  CHECK((qz * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm() < 1e-15);
  CHECK(qz.w() == doctest::Approx(std::sqrt(0.5)));
  CHECK((rotationVectorFromQuaternion(Eigen::Quaterniond::Identity())).norm() == 0.0);
}

// Seed appendix A, checked formula by formula against the matrix path. The typo (ENGINEERING.md
// section 6): eq. A.1 lists the scalar LAST, eq. A.4-A.6 use q0 as the scalar (FIRST).
TEST_CASE("seed appendix A: A.4 is the attitude quaternion (scalar first), A.6 is its body_R_level") {
  mapfix::test::Rng rng(14);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d e = rng.eulerAngles(i, 1e-3);
    const RollPitchYaw rpy{e(0), e(1), e(2)};
    const Eigen::Quaterniond q = attitudeQuaternion(rpy);
    const double q0 = q.w(), q1 = q.x(), q2 = q.y(), q3 = q.z();
    Eigen::Matrix3d a6;  // eq. A.6 with q0 as the scalar part
    a6 << 1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2),
        2 * (q1 * q2 - q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 + q0 * q1),
        2 * (q1 * q3 + q0 * q2), 2 * (q2 * q3 - q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2);
    const Eigen::Matrix3d body_R_level = rotationFromRollPitchYaw(rpy);
    CHECK(maxAbsDiff(a6, body_R_level) < 1e-14);
    CHECK(maxAbsDiff(q.toRotationMatrix(), body_R_level.transpose()) < 1e-14);
    CHECK(quaternionDistance(q, quaternionFromRotation(body_R_level.transpose())) < 1e-14);
    const RollPitchYaw back = rollPitchYawFromAttitudeQuaternion(q);
    CHECK(maxAbsDiff(rotationFromRollPitchYaw(back), body_R_level) < 1e-14);
    if (i % 2 == 0) {  // eq. A.5 (atan of quotients read as atan2) recovers the angles
      CHECK(std::atan2(2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)) ==
            doctest::Approx(rpy.roll_rad));
      CHECK(-std::asin(2 * (q1 * q3 - q0 * q2)) == doctest::Approx(rpy.pitch_rad));
      CHECK(std::atan2(2 * (q1 * q2 + q0 * q3), 1 - 2 * (q2 * q2 + q3 * q3)) == doctest::Approx(rpy.yaw_rad));
    }
  }
}

TEST_CASE("seed appendix A: A.7 yields (x, y, z, w), scalar LAST, of the matrix it is applied to") {
  mapfix::test::Rng rng(15);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = expSO3(rng.uniform(0, 2.5) * rng.unitVector());  // A.7 needs 1 + tr > 0
    const double s = std::sqrt(1 + r.trace());
    const Eigen::Vector4d a7((r(2, 1) - r(1, 2)) / (2 * s), (r(0, 2) - r(2, 0)) / (2 * s),
                             (r(1, 0) - r(0, 1)) / (2 * s), s / 2);
    CHECK(quaternionDistance(quaternionFromXyzw(a7), quaternionFromRotation(r)) < 1e-13);
  }
}

TEST_CASE("so3 exp/log: exp(log R) = R near 0, generic and near pi; log(exp v) = v below pi") {
  mapfix::test::Rng rng(16);
  double worst_r = 0, worst_v = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double scales[] = {1e-12, 1e-7, 1e-3, 1.0, kPi - 1e-3, kPi - 1e-7, kPi - 1e-10};
    const double angle = std::min(kPi, scales[i % 7] * (i % 7 < 3 ? rng.uniform(0.5, 1.0) : 1.0));
    const Eigen::Vector3d v = angle * rng.unitVector();
    const Eigen::Matrix3d r = expSO3(v);
    worst_r = std::max(worst_r, maxAbsDiff(expSO3(logSO3(r)), r));
    if (i % 7 < 4) worst_v = std::max(worst_v, (logSO3(r) - v).norm() / std::max(angle, 1e-300));
  }
  CHECK(worst_r < 1e-14);
  CHECK(worst_v < 1e-9);
  CHECK(maxAbsDiff(expSO3(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity()) == 0.0);
  // Exactly pi about a diagonal axis: log must recover an axis (either sign) and angle pi.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 2).normalized();
  const Eigen::Vector3d w = logSO3(expSO3(kPi * axis));
  CHECK(w.norm() == doctest::Approx(kPi));
  CHECK(std::abs(w.normalized().dot(axis)) == doctest::Approx(1.0));
}

TEST_CASE("so3 Jacobians match central finite differences of exp and log") {
  mapfix::test::Rng rng(17);
  double worst_l = 0, worst_r = 0, worst_inv = 0, worst_log = 0;
  const double h = 1e-6;
  for (int i = 0; i < 300; ++i) {
    const double scales[] = {1e-9, 1e-5, 0.3, 1.5, 3.0};
    const Eigen::Vector3d w = scales[i % 5] * rng.uniform(0.5, 1.0) * rng.unitVector();
    const Eigen::Matrix3d r = expSO3(w);
    Eigen::Matrix3d num_l, num_r, num_log;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(k);
      num_l.col(k) =
          (logSO3(expSO3(w + d) * r.transpose()) - logSO3(expSO3(w - d) * r.transpose())) / (2 * h);
      num_r.col(k) =
          (logSO3(r.transpose() * expSO3(w + d)) - logSO3(r.transpose() * expSO3(w - d))) / (2 * h);
      num_log.col(k) = (logSO3(expSO3(d) * r) - logSO3(expSO3(-d) * r)) / (2 * h);
    }
    worst_l = std::max(worst_l, maxAbsDiff(num_l, leftJacobianSO3(w)));
    worst_r = std::max(worst_r, maxAbsDiff(num_r, leftJacobianSO3(-w)));
    worst_log = std::max(worst_log, maxAbsDiff(num_log, leftJacobianInverseSO3(w)));
    worst_inv = std::max(
        worst_inv, maxAbsDiff(leftJacobianSO3(w) * leftJacobianInverseSO3(w), Eigen::Matrix3d::Identity()));
  }
  CHECK(worst_l < 1e-8);
  CHECK(worst_r < 1e-8);
  CHECK(worst_log < 1e-7);
  CHECK(worst_inv < 1e-12);
}
