#include "burrow/tunnel/wall_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "burrow/tunnel/spline.h"
#include "burrow/tunnel/straight_segments.h"
#include "burrow/tunnel/wall_radius.h"

namespace burrow::tunnel {

namespace {

using Eigen::Vector3d;

Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

// The nearest point of the pieces to x: its segment k, the parameter t on it and the distance.
struct Nearest {
  std::size_t segment = 0;
  double t = 0;
  double distance = std::numeric_limits<double>::infinity();
  Vector3d normal = Vector3d::Zero();  // from the nearest point to x, unit (0 when on it)
};

Nearest nearest_on(const std::vector<Vector3d>& corners, const Vector3d& x) {
  Nearest best;
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    const Vector3d ab = corners[k + 1] - corners[k];
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((x - corners[k]).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const Vector3d off = x - corners[k] - t * ab;
    const double d = off.norm();
    if (d < best.distance) {
      best.segment = k;
      best.t = t;
      best.distance = d;
      best.normal = d > 0 ? Vector3d(off / d) : Vector3d::Zero();
    }
  }
  return best;
}

// Lexicographic order, so that sums run the same way whatever order the caller's rows are in.
std::vector<Vector3d> sorted(std::span<const Vec3> points) {
  std::vector<Vec3> copy(points.begin(), points.end());
  std::sort(copy.begin(), copy.end());
  std::vector<Vector3d> out;
  out.reserve(copy.size());
  for (const Vec3& p : copy)
    out.push_back(vec(p));
  return out;
}

}  // namespace

std::vector<Vec3> points_along(std::span<const Vec3> corners, std::size_t count) {
  assert(corners.size() >= 2 && count >= 2);
  std::vector<double> walked{0};
  for (std::size_t k = 1; k < corners.size(); ++k)
    walked.push_back(walked.back() + (vec(corners[k]) - vec(corners[k - 1])).norm());
  std::vector<Vec3> out;
  out.reserve(count);
  std::size_t k = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const double s = walked.back() * double(i) / double(count - 1);
    while (k + 2 < corners.size() && walked[k + 1] < s)
      ++k;
    const double length = walked[k + 1] - walked[k];
    const double t = length > 0 ? std::clamp((s - walked[k]) / length, 0.0, 1.0) : 0.0;
    const Vector3d x = vec(corners[k]) + t * (vec(corners[k + 1]) - vec(corners[k]));
    out.push_back({x.x(), x.y(), x.z()});
  }
  out.front() = corners.front();
  out.back() = corners.back();
  return out;
}

WallFit fit_straight_walls(std::span<const Vec3> knots, std::span<const Vec3> inside_points,
                           std::span<const Vec3> outside_points, const WallFitSettings& settings) {
  assert(knots.size() >= 4 && settings.diameter > 0 && settings.knot_spacing > 0);
  const std::vector<TunnelSample> samples = sample_by_arc_length(knots, 300);
  std::vector<Vector3d> corners;
  for (const std::size_t i : douglas_peucker(samples, settings.tolerance))
    corners.push_back(vec(samples[i].position));
  if (corners.size() < 2 || (corners.back() - corners.front()).norm() <= 0)
    return {};
  const std::vector<Vector3d> all_inside = sorted(inside_points);
  const std::vector<Vector3d> all_outside = sorted(outside_points);

  // The starting radius: the wall radius of the grains near the starting pieces.
  std::vector<double> near_in, near_out;
  for (const Vector3d& x : all_inside)
    if (const double d = nearest_on(corners, x).distance; d <= 4 * settings.diameter)
      near_in.push_back(d);
  for (const Vector3d& x : all_outside)
    if (const double d = nearest_on(corners, x).distance; d <= 4 * settings.diameter)
      near_out.push_back(d);
  const double radius0 = wall_radius(near_in, near_out, settings.margin, settings.kept_weight);
  if (radius0 <= 0)
    return {};
  const double reach = radius0 + 2 * settings.diameter;
  std::vector<Vector3d> inside, outside;
  for (const Vector3d& x : all_inside)
    if (nearest_on(corners, x).distance < reach)
      inside.push_back(x);
  for (const Vector3d& x : all_outside)
    if (nearest_on(corners, x).distance < reach)
      outside.push_back(x);

  // Levenberg–Marquardt over the corners (3 unknowns each) and the radius (the last).
  const std::size_t n = corners.size();
  const auto unknowns = static_cast<Eigen::Index>(3 * n + 1);
  const std::vector<Vector3d> start = corners;
  const double root_weight = std::sqrt(settings.kept_weight);
  const double s = settings.stiffness;
  const auto cost_of = [&](const std::vector<Vector3d>& c, double rho) {
    double cost = 0;
    for (const Vector3d& x : inside) {
      const double r = std::max(0.0, nearest_on(c, x).distance - rho + settings.margin);
      cost += r * r;
    }
    for (const Vector3d& x : outside) {
      const double r = std::max(0.0, rho + settings.margin - nearest_on(c, x).distance);
      cost += settings.kept_weight * r * r;
    }
    for (std::size_t k = 0; k < n; ++k)
      cost += s * s * (c[k] - start[k]).squaredNorm();
    return cost;
  };
  double rho = radius0;
  double cost = cost_of(corners, rho);
  double damping = 1e-3;
  Eigen::MatrixXd normal(unknowns, unknowns);
  Eigen::VectorXd gradient(unknowns);
  // One hinge residual r with dr/dd = sign_d and dr/dρ = sign_rho.
  const auto add = [&](const Nearest& at, double r, double sign_d, double sign_rho) {
    Eigen::Matrix<double, 7, 1> j;  // d r / d (corner k, corner k + 1, ρ)
    j.segment<3>(0) = -sign_d * (1 - at.t) * at.normal;
    j.segment<3>(3) = -sign_d * at.t * at.normal;
    j(6) = sign_rho;
    const Eigen::Index a = static_cast<Eigen::Index>(3 * at.segment), last = unknowns - 1;
    const Eigen::Index index[7] = {a, a + 1, a + 2, a + 3, a + 4, a + 5, last};
    for (int p = 0; p < 7; ++p) {
      gradient(index[p]) += j(p) * r;
      for (int q = 0; q < 7; ++q)
        normal(index[p], index[q]) += j(p) * j(q);
    }
  };
  for (int iteration = 0; iteration < settings.max_iterations; ++iteration) {
    normal.setZero();
    gradient.setZero();
    for (const Vector3d& x : inside) {
      const Nearest at = nearest_on(corners, x);
      if (const double r = at.distance - rho + settings.margin; r > 0)
        add(at, r, 1, -1);
    }
    for (const Vector3d& x : outside) {
      const Nearest at = nearest_on(corners, x);
      if (const double r = root_weight * (rho + settings.margin - at.distance); r > 0)
        add(at, r, -root_weight, root_weight);
    }
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) {
        const auto i = static_cast<Eigen::Index>(3 * k) + c;
        normal(i, i) += s * s;
        gradient(i) += s * s * (corners[k][c] - start[k][c]);
      }
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      for (Eigen::Index i = 0; i < unknowns; ++i)
        damped(i, i) += damping * (normal(i, i) + 1e-12);
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      std::vector<Vector3d> trial = corners;
      for (std::size_t k = 0; k < n; ++k)
        trial[k] += step.segment<3>(static_cast<Eigen::Index>(3 * k));
      const double trial_rho = rho + step(unknowns - 1);
      const double trial_cost = cost_of(trial, trial_rho);
      if (trial_cost < cost) {
        const bool converged = cost - trial_cost <= 1e-12 * cost;
        corners = std::move(trial);
        rho = trial_rho;
        cost = trial_cost;
        damping = std::max(1e-9, damping / 3);
        improved = true;
        if (converged)
          iteration = settings.max_iterations;
      } else {
        damping *= 4;
      }
    }
    if (!improved)
      break;
  }

  WallFit fit;
  double length = 0;
  for (std::size_t k = 0; k + 1 < n; ++k)
    length += (corners[k + 1] - corners[k]).norm();
  for (const Vector3d& c : corners)
    fit.corners.push_back({c.x(), c.y(), c.z()});
  fit.radius = rho;
  if (length <= 0 || !std::isfinite(length))
    return {};
  const auto count = static_cast<std::size_t>(
      std::max<long long>(4, std::llround(length / settings.knot_spacing) + 1));
  std::vector<Vec3> knots_along = points_along(fit.corners, count);
  // Where the grains pulled the pieces away from the first curve — two tunnels' grains
  // mixed at a crossing, another's beyond an end — the first curve is kept: farther than a
  // grain diameter anywhere, or a quarter of one in RMS.
  std::vector<Vector3d> first;
  for (const TunnelSample& sample : samples)
    first.push_back(vec(sample.position));
  double farthest = 0, squares = 0;
  const std::vector<TunnelSample> refitted = sample_by_arc_length(knots_along, samples.size());
  for (const TunnelSample& sample : refitted) {
    const double d = nearest_on(first, vec(sample.position)).distance;
    farthest = std::max(farthest, d);
    squares += d * d;
  }
  if (farthest > settings.diameter ||
      std::sqrt(squares / double(refitted.size())) > settings.diameter / 4)
    return fit;  // corners and radius for the caller to see, no knots
  fit.knots = std::move(knots_along);
  return fit;
}

}  // namespace burrow::tunnel
