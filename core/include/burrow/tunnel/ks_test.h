#pragma once
// Two-sample Kolmogorov–Smirnov test: do removed and kept grains come from the same
// volume distribution? (notes/science.md §3, "Checks with known answers").

#include <cstddef>
#include <span>

namespace burrow::tunnel {

struct KsResult {
  double statistic = 0;  ///< D = sup |F₁ − F₂|
  double p_value = 1;    ///< two-sided
  bool exact = false;    ///< p from the exact distribution (small samples) or asymptotic
};

/// The asymptotic Kolmogorov distribution's tail Q(λ) = 2 Σ_{k≥1} (−1)^(k−1) e^(−2k²λ²)
/// (1 for λ ≤ 0): Q(1.36) = 0.0495, Q(1.00) = 0.2700.
[[nodiscard]] double kolmogorov_tail(double lambda);

/// D and the two-sided p-value of samples `a` and `b` (any order; NaN refused with
/// ParameterError, empty samples give D = 0, p = 1). When n₁·n₂ ≤ 10,000 the p-value is
/// exact — the probability, under the null, of a D at least as large, counted over lattice
/// paths (Hodges 1957), valid without ties — otherwise asymptotic: Q(λ) with
/// λ = (√nₑ + 0.12 + 0.11/√nₑ) D, nₑ = n₁n₂/(n₁+n₂) (Stephens 1970).
[[nodiscard]] KsResult ks_two_sample(std::span<const double> a, std::span<const double> b);

}  // namespace burrow::tunnel
