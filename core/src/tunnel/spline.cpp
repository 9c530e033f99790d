#include "burrow/tunnel/spline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

#include "burrow/error.h"

namespace burrow::tunnel {

namespace {

// Knot vector value u_i of the clamped uniform cubic B-spline with n control points.
double knot_value(std::size_t n, std::ptrdiff_t i) {
  const auto spans = static_cast<std::ptrdiff_t>(n) - 3;
  return std::clamp(double(i - 3) / double(spans), 0.0, 1.0);
}

// The span s (0 ≤ s < spans) holding t, and the four basis values (and derivatives) of the
// control points s .. s+3 at t (Cox–de Boor).
struct Basis {
  std::size_t first = 0;
  std::array<double, 4> value{}, derivative{};
};

Basis basis(std::size_t n, double t) {
  const std::size_t spans = n - 3;
  t = std::clamp(t, 0.0, 1.0);
  const std::size_t s =
      std::min<std::size_t>(static_cast<std::size_t>(t * double(spans)), spans - 1);
  // Knot index of the span's start: u_{s+3} ≤ t < u_{s+4}.
  const auto k = static_cast<std::ptrdiff_t>(s) + 3;
  auto u = [&](std::ptrdiff_t i) { return knot_value(n, i); };
  // Degree 0..3 by the triangular scheme.
  std::array<double, 4> N{1, 0, 0, 0};
  std::array<double, 4> left{}, right{};
  std::array<double, 3> N2{};  // degree-2 values, for the derivative
  for (int p = 1; p <= 3; ++p) {
    left[p] = t - u(k + 1 - p);
    right[p] = u(k + p) - t;
    double saved = 0;
    for (int r = 0; r < p; ++r) {
      const double denominator = right[r + 1] + left[p - r];
      const double temp = denominator != 0 ? N[r] / denominator : 0;
      N[r] = saved + right[r + 1] * temp;
      saved = left[p - r] * temp;
    }
    N[p] = saved;
    if (p == 2)
      N2 = {N[0], N[1], N[2]};
  }
  Basis b;
  b.first = s;
  b.value = N;
  // dN_{i,3}/dt = 3 [N_{i,2}/(u_{i+3} − u_i) − N_{i+1,2}/(u_{i+4} − u_{i+1})].
  for (int r = 0; r < 4; ++r) {
    const auto i = static_cast<std::ptrdiff_t>(s) + r;
    const double a = r >= 1 ? N2[r - 1] : 0.0;  // N_{i,2}
    const double c = r <= 2 ? N2[r] : 0.0;      // N_{i+1,2}
    const double da = u(i + 3) - u(i), dc = u(i + 4) - u(i + 1);
    b.derivative[r] = 3 * ((da > 0 ? a / da : 0) - (dc > 0 ? c / dc : 0));
  }
  return b;
}

}  // namespace

CurvePoint evaluate_spline(std::span<const Vec3> knots, double t) {
  assert(knots.size() >= 4);
  const Basis b = basis(knots.size(), t);
  CurvePoint out;
  for (int r = 0; r < 4; ++r) {
    const Vec3& k = knots[b.first + r];
    for (int d = 0; d < 3; ++d) {
      out.position[d] += b.value[r] * k[d];
      out.derivative[d] += b.derivative[r] * k[d];
    }
  }
  return out;
}

std::pair<double, double> knot_support(std::size_t knot_count, std::size_t k) {
  const auto i = static_cast<std::ptrdiff_t>(k);
  return {knot_value(knot_count, i), knot_value(knot_count, i + 4)};
}

std::vector<Vec3> fit_spline(std::span<const Vec3> points, std::size_t knot_count,
                             std::optional<std::span<const double>> parameters, double smoothing) {
  if (knot_count < 4 || points.size() < knot_count)
    throw ParameterError("spline fit: " + std::to_string(points.size()) + " points for " +
                         std::to_string(knot_count) + " knots; expected at least as many " +
                         "points as knots, and at least 4 knots");
  std::vector<double> t(points.size());
  if (parameters) {
    if (parameters->size() != points.size())
      throw ParameterError("spline fit: one parameter per point expected");
    std::copy(parameters->begin(), parameters->end(), t.begin());
  } else {
    double total = 0;
    for (std::size_t i = 1; i < points.size(); ++i) {
      total += std::hypot(points[i][0] - points[i - 1][0], points[i][1] - points[i - 1][1],
                          points[i][2] - points[i - 1][2]);
      t[i] = total;
    }
    if (!(total > 0))
      throw ParameterError("spline fit: the points are all at one place");
    for (double& v : t)
      v /= total;
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || (i > 0 && !(t[i] >= t[i - 1])))
      throw ParameterError("spline fit: parameters must be finite and increasing");
    for (double c : points[i])
      if (!std::isfinite(c))
        throw ParameterError("spline fit: a point is NaN or infinite");
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(Eigen::Index(points.size()), Eigen::Index(knot_count));
  Eigen::MatrixXd P(Eigen::Index(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Basis b = basis(knot_count, t[i]);
    for (int r = 0; r < 4; ++r)
      B(Eigen::Index(i), Eigen::Index(b.first + r)) = b.value[r];
    for (int d = 0; d < 3; ++d)
      P(Eigen::Index(i), d) = points[i][d];
  }
  // Optional second-difference penalty (a P-spline): keeps knots over stretches without
  // points defined, they then interpolate their neighbours.
  Eigen::MatrixXd X;
  if (smoothing > 0) {
    Eigen::MatrixXd normal = B.transpose() * B;
    const double weight = smoothing * normal.trace() / double(knot_count);
    const double d[3] = {1, -2, 1};
    for (std::size_t k = 1; k + 1 < knot_count; ++k)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          normal(Eigen::Index(k) - 1 + i, Eigen::Index(k) - 1 + j) += weight * d[i] * d[j];
    X = normal.ldlt().solve(B.transpose() * P);
  } else {
    X = B.colPivHouseholderQr().solve(P);
  }
  std::vector<Vec3> knots(knot_count);
  for (std::size_t k = 0; k < knot_count; ++k)
    knots[k] = {X(Eigen::Index(k), 0), X(Eigen::Index(k), 1), X(Eigen::Index(k), 2)};
  return knots;
}

double digging_angle(const Vec3& direction) {
  const double norm = std::hypot(direction[0], direction[1], direction[2]);
  if (!(norm > 0))
    return 0;
  return std::asin(std::min(1.0, std::abs(direction[2]) / norm));
}

std::vector<TunnelSample> sample_by_arc_length(std::span<const Vec3> knots, std::size_t count) {
  assert(knots.size() >= 4 && count >= 2);
  const std::size_t spans = knots.size() - 3;
  // 16-point Gauss–Legendre nodes and weights on [−1, 1] (positive half).
  static constexpr std::array<double, 8> x{
      0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
      0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
  static constexpr std::array<double, 8> w{
      0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
      0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
  auto speed = [&](double t) {
    const Vec3 d = evaluate_spline(knots, t).derivative;
    return std::hypot(d[0], d[1], d[2]);
  };
  // The 16-point rule on one interval of the parameter.
  auto length_between = [&](double a, double b) {
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double sum = 0;
    for (int i = 0; i < 8; ++i)
      sum += w[i] * (speed(mid - half * x[i]) + speed(mid + half * x[i]));
    return sum * half;
  };
  // A table of the arc length at eight points per span, each interval by its own rule: a
  // knot dragged far off the tunnel makes the speed vary sharply within a span, and one
  // 16-point rule per span was then off by 6·10⁻⁶ of the length against SciPy
  // (tests/crosscheck/scipy_tunnels.py). Each sample then needs only a few Newton steps
  // inside one interval — a knot edit re-derives its tunnel while the app drags it.
  constexpr std::size_t per_span = 8;
  const std::size_t intervals = spans * per_span;
  const double step = 1.0 / double(intervals);
  std::vector<double> cumulative(intervals + 1, 0.0);
  for (std::size_t j = 0; j < intervals; ++j)
    cumulative[j + 1] = cumulative[j] + length_between(double(j) * step, double(j + 1) * step);
  const double total = cumulative.back();
  std::vector<TunnelSample> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double target = total * double(i) / double(count - 1);
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    const std::size_t j = std::min<std::size_t>(
        intervals - 1,
        static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - cumulative.begin()) - 1)));
    const double a = double(j) * step, b = double(j + 1) * step;
    const double width = cumulative[j + 1] - cumulative[j];
    // Newton on L(t) − target from the linear guess; L is monotone within the interval.
    double t = width > 0 ? a + (b - a) * std::clamp((target - cumulative[j]) / width, 0.0, 1.0) : a;
    for (int iteration = 0; iteration < 6; ++iteration) {
      const double v = speed(t);
      const double residual = cumulative[j] + length_between(a, t) - target;
      if (!(v > 0) || std::abs(residual) <= 1e-13 * total)
        break;
      t = std::clamp(t - residual / v, a, b);
    }
    const CurvePoint p = evaluate_spline(knots, t);
    const double v = std::hypot(p.derivative[0], p.derivative[1], p.derivative[2]);
    TunnelSample& sample = out[i];
    sample.arc_length = target;
    sample.position = p.position;
    if (v > 0)
      sample.tangent = {p.derivative[0] / v, p.derivative[1] / v, p.derivative[2] / v};
    sample.digging_angle = digging_angle(sample.tangent);
  }
  return out;
}

}  // namespace burrow::tunnel
