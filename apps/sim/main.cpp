// mapfix-sim: synthetic frames with exact ground truth (docs/SIMULATOR.md).
#include <cstdio>
#include <string>

#include "sim_args.hpp"
#include "sim_run.hpp"

int main(int argc, char** argv) {
  mapfix::sim_app::SimOptions options;
  bool help = false;
  std::string error;
  if (!mapfix::sim_app::parseSimArgs(argc, argv, &options, &help, &error)) {
    std::fprintf(stderr, "mapfix-sim: %s\n%s", error.c_str(), mapfix::sim_app::simUsage());
    return 2;
  }
  if (help) {
    std::fputs(mapfix::sim_app::simUsage(), stdout);
    return 0;
  }
  if (!mapfix::sim_app::runSimulation(options, &error)) {
    std::fprintf(stderr, "mapfix-sim: %s\n", error.c_str());
    return 1;
  }
  if (!options.quiet) std::printf("mapfix-sim: wrote %s\n", options.out_dir.c_str());
  return 0;
}
