#include <cmath>

#include "mapfix/fuse/chi_square.hpp"
#include "mapfix_test.hpp"

// Reference quantiles from standard chi-square tables (e.g. NIST/SEMATECH handbook 1.3.6.7.4).
TEST_CASE("chi-square quantiles match published tables") {
  struct Row {
    double p;
    int dof;
    double x;
  };
  const Row rows[] = {{0.95, 1, 3.841},   {0.99, 1, 6.635},    {0.95, 2, 5.991},   {0.99, 3, 11.345},
                      {0.95, 6, 12.592},  {0.99, 6, 16.812},   {0.999, 6, 22.458}, {0.05, 10, 3.940},
                      {0.999, 3, 16.266}, {0.95, 100, 124.342}};
  for (const Row& row : rows) {
    CAPTURE(row.dof);
    CAPTURE(row.p);
    CHECK(mapfix::chiSquareQuantile(row.p, row.dof) == doctest::Approx(row.x).epsilon(2e-4));
    CHECK(mapfix::chiSquareCdf(row.x, row.dof) == doctest::Approx(row.p).epsilon(5e-4));
  }
}

TEST_CASE("chi-square cdf closed forms for 2 dof and edge cases") {
  for (double x : {0.1, 1.0, 4.0, 30.0})
    CHECK(mapfix::chiSquareCdf(x, 2) == doctest::Approx(1.0 - std::exp(-x / 2)));
  CHECK(mapfix::chiSquareCdf(-1.0, 3) == 0.0);
  CHECK(mapfix::chiSquareQuantile(1.0, 3) == 0.0);
  CHECK(mapfix::chiSquareQuantile(0.5, 0) == 0.0);
}
