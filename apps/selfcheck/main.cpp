// mapfix-selfcheck: runs the geometry self-checks on the embedded default and prints each check's
// worst error against its limit. Exit status 0 when every check passes, 1 otherwise.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "checks.hpp"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf(
          "usage: mapfix-selfcheck\n  Geometry self-checks on the embedded default camera; exit 1 on any "
          "failure.\n");
      return 0;
    }
    std::fprintf(stderr, "mapfix-selfcheck: unknown argument '%s' (try --help)\n", argv[i]);
    return 2;
  }
  const mapfix::Intrinsics k = mapfix::selfcheck::defaultIntrinsics();
  std::printf("mapfix-selfcheck: geometry on the embedded default (%dx%d, fx = fy = %.0f px)\n\n", k.width,
              k.height, k.fx);
  std::printf("%-44s %12s %10s  %s\n", "check", "worst error", "limit", "result");
  const auto start = std::chrono::steady_clock::now();
  int failed = 0, total = 0;
  for (const mapfix::selfcheck::Check& c : mapfix::selfcheck::allChecks(2024u)) {
    const double worst = c.worstError();
    const bool pass = std::isfinite(worst) && worst <= c.limit;
    failed += pass ? 0 : 1;
    ++total;
    std::printf("%-44s %9.2e %-2s %7.0e %-2s  %s\n", c.name.c_str(), worst, c.unit.c_str(), c.limit,
                c.unit.c_str(), pass ? "pass" : "FAIL");
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("\n%d/%d checks passed in %.0f ms\n", total - failed, total, ms);
  return failed == 0 ? 0 : 1;
}
