#pragma once
// Chi-square distribution for the Mahalanobis gates. Computed from the regularized incomplete
// gamma function so any degree of freedom and probability can be configured (no table to go
// stale); meant for init time, not the frame path (it iterates).
#include <cstdint>

namespace mapfix {

// P(X <= x) for X ~ chi-square with `dof` degrees of freedom (dof >= 1, x >= 0).
double chiSquareCdf(double x, std::int32_t dof);
// The x with chiSquareCdf(x, dof) == probability (0 < probability < 1), to ~1e-10 relative.
double chiSquareQuantile(double probability, std::int32_t dof);

}  // namespace mapfix
