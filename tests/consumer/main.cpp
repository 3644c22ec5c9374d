// Uses the installed headers and library: a pose round trip through mapfix::core.
#include <cstdio>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/geometry/so3.hpp"

int main() {
  const mapfix::Pose camera_T_model(mapfix::expSO3(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  const double err = (camera_T_model * camera_T_model.inverse()).matrix().isIdentity(1e-12) ? 0.0 : 1.0;
  std::printf("consumer: pose round trip %s\n", err == 0.0 ? "ok" : "FAILED");
  return err == 0.0 ? 0 : 1;
}
