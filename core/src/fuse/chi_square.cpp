#include "mapfix/fuse/chi_square.hpp"

#include <cmath>

namespace mapfix {

namespace {

// Series for P(a, x), good for x < a + 1 (Numerical Recipes 6.2 form, written from the formula).
double lowerGammaSeries(double a, double x) {
  double term = 1.0 / a;
  double sum = term;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Continued fraction for Q(a, x) = 1 - P(a, x) (modified Lentz), good for x >= a + 1.
double upperGammaFraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chiSquareCdf(double x, std::int32_t dof) {
  if (x <= 0.0 || dof < 1) return 0.0;
  const double a = 0.5 * dof;
  const double half_x = 0.5 * x;
  return half_x < a + 1.0 ? lowerGammaSeries(a, half_x) : 1.0 - upperGammaFraction(a, half_x);
}

double chiSquareQuantile(double probability, std::int32_t dof) {
  if (dof < 1 || !(probability > 0.0 && probability < 1.0)) return 0.0;
  // Bracket then bisect: the CDF is monotone, and 200 halvings reach double precision.
  double lo = 0.0;
  double hi = dof + 10.0;
  while (chiSquareCdf(hi, dof) < probability) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chiSquareCdf(mid, dof) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace mapfix
