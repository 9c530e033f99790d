#include "burrow/tunnel/cross_section.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace burrow::tunnel {

namespace {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// ∫ |x − c| ds along the segment p → q, in closed form: with u the position along the
// segment measured from the foot of the perpendicular from c and h that perpendicular's
// length, ∫ √(u² + h²) du = ½ (u √(u² + h²) + h² asinh(u / h)). (A quadrature rule is
// not enough here: when c lies near the segment's line the integrand bends sharply, and
// eight Gauss points were off by 10⁻³ against SciPy on real sections.)
double distance_integral(const Point2& p, const Point2& q, const Point2& c) {
  const double dx = q[0] - p[0], dy = q[1] - p[1];
  const double length = std::hypot(dx, dy);
  if (!(length > 0))
    return 0;
  const double ux = dx / length, uy = dy / length;
  const double along = (c[0] - p[0]) * ux + (c[1] - p[1]) * uy;  // foot of c along p → q
  const double h = std::abs((c[0] - p[0]) * uy - (c[1] - p[1]) * ux);
  const auto primitive = [h](double u) {
    const double r = std::hypot(u, h);
    return 0.5 * (u * r + (h > 0 ? h * h * std::asinh(u / h) : 0.0));
  };
  return primitive(length - along) - primitive(-along);
}

}  // namespace

std::vector<Point2> convex_hull(std::span<const Point2> input) {
  std::vector<Point2> p(input.begin(), input.end());
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3)
    return p;
  std::vector<Point2> hull(2 * p.size());
  std::size_t k = 0;
  for (const Point2& q : p) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], q) <= 0)
      --k;
    hull[k++] = q;
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0)
      --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

CrossSection planar_section(std::span<const Point2> points) {
  CrossSection out;
  out.points = points.size();
  if (points.size() >= 2) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Point2& q : points)
      mean += Eigen::Vector2d(q[0], q[1]);
    mean /= double(points.size());
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
    for (const Point2& q : points) {
      const Eigen::Vector2d d = Eigen::Vector2d(q[0], q[1]) - mean;
      covariance += d * d.transpose();
    }
    const Eigen::Vector2d eigen =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues();
    out.eigenvalue_ratio = eigen[0] > 1e-300 * eigen[1] && eigen[0] > 0 ? eigen[1] / eigen[0] : 1;
    // E|x − x̄|² over a uniform disc is R²/2; n/(n−1) undoes the sample mean's bias.
    const double n = double(points.size());
    out.moment_radius = std::sqrt(2 * covariance.trace() / (n - 1));
  }
  const std::vector<Point2> hull = convex_hull(points);
  if (hull.size() < 3)
    return out;
  // Area centroid of the polygon (shoelace).
  double area2 = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2& a = hull[i];
    const Point2& b = hull[(i + 1) % hull.size()];
    const double c = a[0] * b[1] - b[0] * a[1];
    area2 += c;
    cx += (a[0] + b[0]) * c;
    cy += (a[1] + b[1]) * c;
  }
  if (!(area2 > 0))
    return out;
  out.centre = {cx / (3 * area2), cy / (3 * area2)};
  double perimeter = 0, integral = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2& a = hull[i];
    const Point2& b = hull[(i + 1) % hull.size()];
    perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
    integral += distance_integral(a, b, out.centre);
  }
  out.radius = integral / perimeter;
  return out;
}

CrossSection cross_section(std::span<const Vec3> centroids, const Vec3& point, const Vec3& tangent,
                           double half_width) {
  const Eigen::Vector3d t = Eigen::Vector3d(tangent[0], tangent[1], tangent[2]).normalized();
  // e1 horizontal when possible: z × t; for a vertical tangent, x.
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(t);
  if (e1.norm() < 1e-9)
    e1 = Eigen::Vector3d::UnitX();
  e1.normalize();
  const Eigen::Vector3d e2 = t.cross(e1);
  const Eigen::Vector3d o(point[0], point[1], point[2]);
  std::vector<Point2> projected;
  for (const Vec3& c : centroids) {
    const Eigen::Vector3d d = Eigen::Vector3d(c[0], c[1], c[2]) - o;
    if (std::abs(d.dot(t)) <= half_width)
      projected.push_back({d.dot(e1), d.dot(e2)});
  }
  return planar_section(projected);
}

}  // namespace burrow::tunnel
