// Every measurement Jacobian against central finite differences through boxPlus, at random states
// and at measurements far from the prediction (where Jr^-1 matters).
#include "fuse_test_util.hpp"
#include "mapfix/fuse/aid_sources.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::EkfState;
using mapfix::EkfVector;
namespace ekf = mapfix::ekf;

template <int M, typename F>
Eigen::Matrix<double, M, ekf::kDim> numericJacobian(const EkfState& x, F residual) {
  constexpr double kStep = 1e-6;
  Eigen::Matrix<double, M, ekf::kDim> j;
  for (int i = 0; i < ekf::kDim; ++i) {
    EkfVector dx = EkfVector::Zero();
    dx(i) = kStep;
    j.col(i) = (residual(mapfix::boxPlus(x, dx)) - residual(mapfix::boxPlus(x, -dx))) / (2 * kStep);
  }
  return j;
}

}  // namespace

TEST_CASE("pose measurement Jacobian matches finite differences") {
  mapfix::test::Gaussian g(11);
  for (int trial = 0; trial < 50; ++trial) {
    const EkfState x = g.state();
    const mapfix::Pose meas = mapfix::test::measurePose(x, 0.5 * g.vector<6>());
    mapfix::PoseJacobian analytic;
    (void)mapfix::poseResidual(x, meas, &analytic);
    const auto numeric =
        numericJacobian<6>(x, [&](const EkfState& y) { return mapfix::poseResidual(y, meas, nullptr); });
    CHECK((analytic - numeric).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("AHRS attitude Jacobian matches finite differences, yaw offset included") {
  mapfix::test::Gaussian g(12);
  for (int trial = 0; trial < 50; ++trial) {
    const EkfState x = g.state();
    const Eigen::Matrix3d level_R_model = mapfix::expSO3(2.0 * g.vector<3>());
    const Eigen::Matrix3d meas = mapfix::expSO3(0.4 * g.vector<3>()) *
                                 mapfix::yawRotation(x.ahrs_yaw_offset_rad) * level_R_model *
                                 x.model_R_camera;
    mapfix::Vec3Jacobian analytic;
    (void)mapfix::attitudeResidual(x, level_R_model, meas, &analytic);
    const auto numeric = numericJacobian<3>(
        x, [&](const EkfState& y) { return mapfix::attitudeResidual(y, level_R_model, meas, nullptr); });
    CHECK((analytic - numeric).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("GPS Jacobian matches finite differences") {
  mapfix::test::Gaussian g(13);
  const EkfState x = g.state();
  const Eigen::Vector3d meas = x.p_model + g.vector<3>();
  mapfix::Vec3Jacobian analytic;
  (void)mapfix::gpsResidual(x, meas, &analytic);
  const auto numeric =
      numericJacobian<3>(x, [&](const EkfState& y) { return mapfix::gpsResidual(y, meas, nullptr); });
  CHECK((analytic - numeric).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("right Jacobian and its inverse: log(R exp(d)) - log(R) ~= Jr^-1(log R) d, Jr Jr^-1 = I") {
  mapfix::test::Gaussian g(14);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d phi = (trial == 0 ? 1e-9 : 1.0) * g.vector<3>();
    const Eigen::Matrix3d prod = mapfix::rightJacobianSO3(phi) * mapfix::rightJacobianInverseSO3(phi);
    CHECK((prod - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-12);
    const Eigen::Vector3d d = 1e-6 * g.vector<3>();
    const Eigen::Vector3d lhs =
        mapfix::logSO3(mapfix::expSO3(phi) * mapfix::expSO3(d)) - mapfix::logSO3(mapfix::expSO3(phi));
    CHECK((lhs - mapfix::rightJacobianInverseSO3(phi) * d).norm() < 1e-11);
    // Jr(phi) d is the rotation-vector step that exp(phi + d) takes on the right of exp(phi).
    const Eigen::Vector3d right = mapfix::logSO3(mapfix::expSO3(phi).transpose() * mapfix::expSO3(phi + d));
    CHECK((right - mapfix::rightJacobianSO3(phi) * d).norm() < 1e-11);
  }
}
