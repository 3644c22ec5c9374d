// mapfix-locate-eval castle|rooms|block [options]: see docs/LOCALIZATION.md.
#include <cstdio>
#include <string>

#include "eval.hpp"

namespace mapfix::locate_eval {

RollPitchYaw simulatedAhrs(const Pose& camera_T_model, UpAxis up, double noise_deg, double yaw_offset_rad,
                           std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, noise_deg * 3.14159265358979 / 180.0);
  RollPitchYaw a = ahrsFromCameraRModel(camera_T_model.rotation, up);
  a.roll_rad += noise(*rng);
  a.pitch_rad += noise(*rng);
  a.yaw_rad += yaw_offset_rad + noise(*rng);
  return a;
}

}  // namespace mapfix::locate_eval

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "castle") return mapfix::locate_eval::runCastle(argc - 1, argv + 1);
  if (what == "rooms") return mapfix::locate_eval::runRooms(argc - 1, argv + 1);
  if (what == "block") return mapfix::locate_eval::runBlock(argc - 1, argv + 1);
  std::fprintf(
      stderr,
      "usage: mapfix-locate-eval castle [--db DB] [--ahrs-out FILE] [--noise-deg D] [--ahrs-seed S]\n"
      "       mapfix-locate-eval rooms [--sweeps N] [--grid-spacing M] [--funnel 0|1]\n"
      "       mapfix-locate-eval block [--frames N] [--sweeps N] [--seed S] [--map-seed S]\n");
  return 2;
}
