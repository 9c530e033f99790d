#include "burrow/tunnel/ks_test.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "burrow/error.h"

namespace burrow::tunnel {

double kolmogorov_tail(double lambda) {
  if (!(lambda > 0))
    return 1;
  // The series converges fast for λ ≳ 0.3; below, Q is 1 to double precision.
  if (lambda < 0.2)
    return 1;
  double sum = 0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += (k % 2 == 1 ? term : -term);
    if (term < 1e-17)
      break;
  }
  return std::clamp(2 * sum, 0.0, 1.0);
}

namespace {

// P(D ≥ d) for samples of sizes m and n under the null: one minus the share of the
// monotone lattice paths from (0,0) to (m,n) that stay inside |i/m − j/n| < d. The path
// counts N(i,j) overflow doubles, so u(i,j) = N(i,j) / C(i+j, i) is carried instead:
// u(i,j) = [i u(i−1,j) + j u(i,j−1)] / (i+j) inside the band, 0 outside.
double exact_p(std::size_t m, std::size_t n, double d) {
  // D·m·n is an integer K (D = |i n − j m| / (m n)); inside means |i n − j m| ≤ K − 1.
  const double limit = std::round(d * double(m) * double(n)) - 0.5;
  auto inside = [&](std::size_t i, std::size_t j) {
    return std::abs(double(i) * double(n) - double(j) * double(m)) < limit;
  };
  std::vector<double> u(n + 1, 0.0);
  u[0] = 1;
  for (std::size_t j = 1; j <= n; ++j)
    u[j] = inside(0, j) ? u[j - 1] : 0.0;
  for (std::size_t i = 1; i <= m; ++i) {
    u[0] = inside(i, 0) ? u[0] : 0.0;
    for (std::size_t j = 1; j <= n; ++j)
      u[j] = inside(i, j) ? (double(i) * u[j] + double(j) * u[j - 1]) / double(i + j) : 0.0;
  }
  return std::clamp(1.0 - u[n], 0.0, 1.0);
}

}  // namespace

KsResult ks_two_sample(std::span<const double> a, std::span<const double> b) {
  for (const auto sample : {a, b})
    for (const double v : sample)
      if (std::isnan(v))
        throw ParameterError("Kolmogorov–Smirnov test: a sample contains NaN");
  KsResult r;
  if (a.empty() || b.empty())
    return r;
  std::vector<double> x(a.begin(), a.end()), y(b.begin(), b.end());
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  const double n1 = double(x.size()), n2 = double(y.size());
  std::size_t i = 0, j = 0;
  double d = 0;
  while (i < x.size() && j < y.size()) {
    const double v = std::min(x[i], y[j]);
    while (i < x.size() && x[i] == v)
      ++i;
    while (j < y.size() && y[j] == v)
      ++j;
    d = std::max(d, std::abs(double(i) / n1 - double(j) / n2));
  }
  r.statistic = d;
  if (n1 * n2 <= 10000) {
    r.exact = true;
    r.p_value = d > 0 ? exact_p(x.size(), y.size(), d) : 1.0;
  } else {
    const double ne = n1 * n2 / (n1 + n2);
    const double s = std::sqrt(ne);
    r.p_value = kolmogorov_tail((s + 0.12 + 0.11 / s) * d);
  }
  return r;
}

}  // namespace burrow::tunnel
