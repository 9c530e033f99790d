#include "burrow/tunnel/wall_radius.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace burrow::tunnel {

double wall_radius(std::span<const double> inside, std::span<const double> outside, double margin,
                   double outside_weight) {
  assert(margin >= 0 && outside_weight > 0);
  if (inside.empty() || outside.empty())
    return 0;
  // E'(ρ)/2 = −Σ_inside max(0, a − ρ) + w Σ_outside max(0, ρ − b), with a = d + margin and
  // b = d − margin: continuous, non-decreasing and linear between the a's and b's, so its
  // zeros are found exactly between two of them.
  std::vector<double> a(inside.begin(), inside.end()), b(outside.begin(), outside.end());
  for (double& x : a)
    x += margin;
  for (double& x : b)
    x -= margin;
  const auto slope_half = [&](double rho) {
    double f = 0;
    for (const double x : a)
      f -= std::max(0.0, x - rho);
    double g = 0;
    for (const double x : b)
      g += std::max(0.0, rho - x);
    return f + outside_weight * g;
  };
  std::vector<double> breaks(a);
  breaks.insert(breaks.end(), b.begin(), b.end());
  std::sort(breaks.begin(), breaks.end());
  // The least ρ where f ≥ 0 (`strictly`: f > 0); E is smallest between the two. Below the
  // first break every inside term is active and no outside one: f rises at a.size(). Above
  // the last, the reverse: it rises at w · b.size().
  const auto crossing = [&](bool strictly) {
    const auto above = [&](double f) { return strictly ? f > 0 : f >= 0; };
    std::size_t lo = 0, hi = breaks.size();  // the first break where f is above, by bisection
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (above(slope_half(breaks[mid])))
        hi = mid;
      else
        lo = mid + 1;
    }
    if (lo == breaks.size())  // beyond the last break, f rises from f(last) ≤ 0
      return breaks.back() - slope_half(breaks.back()) / (outside_weight * double(b.size()));
    const double x1 = breaks[lo], f1 = slope_half(x1);
    if (lo == 0)
      return x1 - f1 / double(a.size());
    const double x0 = breaks[lo - 1], f0 = slope_half(x0);
    return f1 > f0 ? x0 + (0 - f0) * (x1 - x0) / (f1 - f0) : x1;
  };
  return std::max(0.0, 0.5 * (crossing(false) + crossing(true)));
}

}  // namespace burrow::tunnel
