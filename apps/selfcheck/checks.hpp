#pragma once
// The self-checks mapfix-selfcheck runs: each measures the worst error of one geometry property
// over many samples and compares it with a limit.
#include <functional>
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"

namespace mapfix::selfcheck {

struct Check {
  std::string name;
  std::string unit;
  double limit;
  std::function<double()> worstError;
};

// The embedded default camera: Castle-simu's 640x480 pinhole (px = py = 700, u0 = 320, v0 = 240).
Intrinsics defaultIntrinsics();
// The same camera behind a strong barrel lens, for the distortion inverse.
Intrinsics strongDistortionIntrinsics();

std::vector<Check> allChecks(unsigned seed);

}  // namespace mapfix::selfcheck
