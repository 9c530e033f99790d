// Checks with known answers for the tunnel analysis (notes/science.md): the two-sample
// Kolmogorov–Smirnov test, the spline of the tunnel knots, the digging angle, the
// cross sections and the wall radius.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "burrow/error.h"
#include "burrow/tunnel/knot_edit.h"
#include "burrow/tunnel/ks_test.h"
#include "burrow/tunnel/spline.h"

namespace burrow::tunnel {
namespace {

constexpr double pi = std::numbers::pi;

TEST(KolmogorovSmirnov, AsymptoticTailHasItsTabulatedValues) {
  EXPECT_NEAR(kolmogorov_tail(1.36), 0.0495, 5e-5);
  EXPECT_NEAR(kolmogorov_tail(1.00), 0.2700, 5e-5);
  EXPECT_EQ(kolmogorov_tail(0), 1.0);
}

TEST(KolmogorovSmirnov, IdenticalSamplesGiveZeroAndOne) {
  const std::vector<double> a{3, 1, 4, 1, 5, 9, 2, 6};
  const KsResult r = ks_two_sample(a, a);
  EXPECT_EQ(r.statistic, 0);
  EXPECT_EQ(r.p_value, 1);
}

TEST(KolmogorovSmirnov, PaperSizedSamplesAtDTwoPercent) {
  // n₁ = 5,174 removed and n₂ = 50,082 kept grains: D = 0.02 gives p ≈ 0.047. Build two
  // samples whose empirical distributions differ by exactly that much.
  std::vector<double> a(5174), b(50082);
  for (std::size_t i = 0; i < a.size(); ++i)
    a[i] = (double(i) + 0.5) / double(a.size());
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = (double(i) + 0.5) / double(b.size()) + 0.02;
  const KsResult r = ks_two_sample(a, b);
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.statistic, 0.02, 2e-4);  // up to one step 1/5174 of the empirical CDF
  EXPECT_NEAR(r.p_value, 0.047, 0.005);  // dp/dD ≈ −22 here
}

TEST(KolmogorovSmirnov, ExactSmallSampleValues) {
  // m = n = 3, completely separated: D = 1, P(D ≥ 1) = 2 / C(6, 3) = 0.1.
  const std::vector<double> a{1, 2, 3}, b{4, 5, 6};
  const KsResult r = ks_two_sample(a, b);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.statistic, 1.0);
  EXPECT_NEAR(r.p_value, 0.1, 1e-12);
  // m = n = 2 interleaved a b a b: D = 1/2; P(D ≥ 1/2) = 1 (every path reaches 1/2).
  const std::vector<double> c{1, 3}, d{2, 4};
  EXPECT_NEAR(ks_two_sample(c, d).p_value, 1.0, 1e-12);
  // m = 4, n = 5 separated: P = 2 / C(9, 4) = 2/126.
  const std::vector<double> e{1, 2, 3, 4}, f{5, 6, 7, 8, 9};
  EXPECT_NEAR(ks_two_sample(e, f).p_value, 2.0 / 126.0, 1e-12);
}

TEST(KolmogorovSmirnov, RefusesNaN) {
  const std::vector<double> a{1, std::nan("")}, b{1, 2};
  EXPECT_THROW((void)ks_two_sample(a, b), ParameterError);
}

TEST(DiggingAngle, VerticalHorizontalAndHelix) {
  EXPECT_NEAR(digging_angle({0, 0, -1}), pi / 2, 1e-12);
  EXPECT_NEAR(digging_angle({0, 0, 1}), pi / 2, 1e-12);
  EXPECT_NEAR(digging_angle({1, 2, 0}), 0, 1e-12);
  // Helix (R cos s, R sin s, c s): constant atan(c / R) along it, through the spline.
  const double R = 3, c = 1.2;
  std::vector<Vec3> points;
  std::vector<double> s;
  for (int i = 0; i <= 400; ++i) {
    const double u = 4 * pi * i / 400;
    points.push_back({R * std::cos(u), R * std::sin(u), c * u});
    s.push_back(i / 400.0);
  }
  const auto knots = fit_spline(points, 40, s);
  const auto samples = sample_by_arc_length(knots, 300);
  for (std::size_t i = 5; i + 5 < samples.size(); ++i)
    EXPECT_NEAR(samples[i].digging_angle, std::atan(c / R), 2e-3) << i;
}

TEST(Spline, ReproducesCubicPolynomialCurvesExactly) {
  auto cubic = [](double u) {
    return Vec3{1 + 2 * u - u * u + 0.5 * u * u * u, -3 * u + u * u * u, 2 - u * u};
  };
  std::vector<Vec3> points;
  std::vector<double> t;
  for (int i = 0; i <= 50; ++i) {
    t.push_back(i / 50.0);
    points.push_back(cubic(4 * (i / 50.0) - 1));  // parameter affine in the curve's own
  }
  const auto knots = fit_spline(points, 7, t);
  for (int i = 0; i <= 200; ++i) {
    const double u = i / 200.0;
    const Vec3 p = evaluate_spline(knots, u).position, q = cubic(4 * u - 1);
    for (int d = 0; d < 3; ++d)
      ASSERT_NEAR(p[d], q[d], 1e-9) << u;
  }
}

TEST(Spline, StraightLineHasAConstantTangentAndItsLength) {
  std::vector<Vec3> points;
  for (int i = 0; i <= 20; ++i)
    points.push_back({0.1 * i, 0.2 * i, -0.2 * i});
  const auto knots = fit_spline(points, 5);
  const auto samples = sample_by_arc_length(knots, 300);
  ASSERT_EQ(samples.size(), 300u);
  EXPECT_NEAR(samples.back().arc_length, 6.0, 1e-9);  // |(2, 4, −4)|
  for (const auto& s : samples) {
    EXPECT_NEAR(s.tangent[0], 1.0 / 3, 1e-9);
    EXPECT_NEAR(s.tangent[1], 2.0 / 3, 1e-9);
    EXPECT_NEAR(s.tangent[2], -2.0 / 3, 1e-9);
    EXPECT_NEAR(s.digging_angle, std::asin(2.0 / 3), 1e-9);
  }
  // Uniform in arc length.
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const Vec3& a = samples[i - 1].position;
    const Vec3& b = samples[i].position;
    EXPECT_NEAR(std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]), 6.0 / 299, 1e-9);
  }
}

TEST(Spline, MovingOneKnotChangesOnlyTheSpansItSupports) {
  std::vector<Vec3> knots;
  for (int i = 0; i < 10; ++i)
    knots.push_back({double(i), std::sin(i), 0.3 * i});
  std::vector<Vec3> moved = knots;
  const std::size_t k = 4;
  moved[k][1] += 1.0;
  const auto [begin, end] = knot_support(knots.size(), k);
  EXPECT_NEAR(begin, 1.0 / 7, 1e-12);  // 7 spans; knot 4 supports spans 1..4
  EXPECT_NEAR(end, 5.0 / 7, 1e-12);
  int changed_inside = 0;
  for (int i = 0; i <= 700; ++i) {
    const double t = i / 700.0;
    const Vec3 a = evaluate_spline(knots, t).position, b = evaluate_spline(moved, t).position;
    const double change = std::abs(a[1] - b[1]);
    if (t <= begin || t >= end)
      EXPECT_LT(change, 1e-12) << t;
    else if (change > 1e-6)
      ++changed_inside;
  }
  EXPECT_GT(changed_inside, 290);
  // The ends are the first and last knot.
  EXPECT_NEAR(evaluate_spline(knots, 0).position[1], knots.front()[1], 1e-12);
  EXPECT_NEAR(evaluate_spline(knots, 1).position[1], knots.back()[1], 1e-12);
}

TEST(Spline, RefusesTooFewPointsAndNaN) {
  const std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_THROW((void)fit_spline(three, 4), ParameterError);
  std::vector<Vec3> bad(6, Vec3{0, 0, 0});
  for (int i = 0; i < 6; ++i)
    bad[i][0] = i;
  bad[3][1] = std::nan("");
  EXPECT_THROW((void)fit_spline(bad, 4), ParameterError);
}

}  // namespace
}  // namespace burrow::tunnel

#include "burrow/tunnel/cross_section.h"

namespace burrow::tunnel {
namespace {

TEST(CrossSection, CircleGivesItsRadius) {
  std::vector<Point2> circle;
  for (int i = 0; i < 720; ++i)
    circle.push_back({2 + 1.5 * std::cos(2 * pi * i / 720), -1 + 1.5 * std::sin(2 * pi * i / 720)});
  const CrossSection s = planar_section(circle);
  EXPECT_NEAR(s.radius, 1.5, 1e-4);  // the 720-gon's own mean distance
  EXPECT_NEAR(s.centre[0], 2, 1e-12);
  EXPECT_NEAR(s.centre[1], -1, 1e-12);
  EXPECT_NEAR(s.eigenvalue_ratio, 1, 1e-9);
}

TEST(CrossSection, SquareGivesTheArcLengthMean) {
  // Half-side a: by arc length along the edges the mean distance is
  // (1/2)(√2 + ln(1 + √2)) a = 1.1478 a (not √2 a over vertices, nor a over edge middles).
  const double a = 0.7;
  std::vector<Point2> square{{-a, -a}, {a, -a}, {a, a}, {-a, a}, {0, 0}, {0.1, 0.3}};
  const CrossSection s = planar_section(square);
  EXPECT_NEAR(s.radius / a, 0.5 * (std::sqrt(2.0) + std::log(1 + std::sqrt(2.0))), 1e-6);
  EXPECT_NEAR(s.radius / a, 1.1478, 1e-4);
  EXPECT_EQ(convex_hull(square).size(), 4u);
}

TEST(CrossSection, FilledEllipseGivesTheSquaredAxisRatio) {
  // Points on a fine grid inside x²/a² + y²/b² ≤ 1: covariance a²/4, b²/4.
  const double a = 3, b = 1.2;
  std::vector<Point2> ellipse;
  for (int i = -300; i <= 300; ++i)
    for (int j = -300; j <= 300; ++j) {
      const double x = a * i / 300.0, y = b * j / 300.0;
      if (x * x / (a * a) + y * y / (b * b) <= 1)
        ellipse.push_back(
            {x * std::cos(0.3) - y * std::sin(0.3), x * std::sin(0.3) + y * std::cos(0.3)});
    }
  EXPECT_NEAR(planar_section(ellipse).eigenvalue_ratio, (a / b) * (a / b), 0.01);
}

TEST(CrossSection, ProjectsOnlyPointsNearThePlane) {
  // A vertical tube of radius 2 around the z axis: sections anywhere along it give 2.
  std::vector<Vec3> tube;
  for (int k = 0; k < 50; ++k)
    for (int i = 0; i < 60; ++i)
      tube.push_back(
          {2 * std::cos(2 * pi * i / 60 + k), 2 * std::sin(2 * pi * i / 60 + k), 0.2 * k});
  const CrossSection s = cross_section(tube, {0, 0, 5}, {0, 0, -1}, 0.25);
  EXPECT_EQ(s.points, 180u);  // three rings within ±0.25
  EXPECT_NEAR(s.radius, 2, 0.01);
  EXPECT_NEAR(s.centre[0], 0, 1e-9);
  // Tilted plane through the same tube: an ellipse, larger mean distance.
  const CrossSection tilted = cross_section(tube, {0, 0, 5}, {0, 0.6, 0.8}, 0.25);
  EXPECT_GT(tilted.radius, 2.0);
  EXPECT_GT(tilted.eigenvalue_ratio, 1.3);
}

}  // namespace
}  // namespace burrow::tunnel

#include "burrow/tunnel/dug_space.h"
#include "burrow/tunnel/tunnels.h"
#include "burrow/tunnel/wall_fit.h"

namespace burrow::tunnel {
namespace {

// Grains in two straight tunnels dug over five frames from the surface (z = 60 mm): one at
// 35° below the horizontal, one vertical, far apart, each a tube of grains of radius 3 mm,
// plus kept grains around them.
struct Dig {
  GrainTable grains;
  Excavation excavation;
};

// Grains at `centroid` (ids from 1) removed at `frame` (−1 never), frames 0..last 10 minutes
// apart.
Dig dig_of(const std::vector<Vec3>& centroid, const std::vector<std::int32_t>& frame, int last) {
  Dig d;
  d.grains.resize(centroid.size());
  for (std::size_t r = 0; r < centroid.size(); ++r) {
    d.grains.id[r] = static_cast<std::uint32_t>(r + 1);
    d.grains.centroid[r] = centroid[r];
  }
  for (int f = 0; f <= last; ++f) {
    d.excavation.frame_indices.push_back(f);
    d.excavation.frame_times_minutes.push_back(10.0 * f);
  }
  d.excavation.removal_frame = frame;
  d.excavation.moved.assign(centroid.size(), 0);
  return d;
}

// `count` removed grains spread along the segment from `start` along unit `dir` for
// `length` (m), each within `radius` of it, removed at frame_of(arc length).
template <typename FrameOf>
void add_tube(std::vector<Vec3>& centroid, std::vector<std::int32_t>& frame,
              const Eigen::Vector3d& start, const Eigen::Vector3d& dir, double length, int count,
              double radius, std::mt19937_64& rng, FrameOf frame_of) {
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < count; ++i) {
    const double s = length * (i + 0.5) / count;
    Eigen::Vector3d off(u(rng), u(rng), u(rng));
    off -= off.dot(dir) * dir;
    if (off.norm() > 1)
      off.normalize();
    const Eigen::Vector3d p = start + s * dir + radius * off;
    centroid.push_back({p[0], p[1], p[2]});
    frame.push_back(frame_of(s));
  }
}

Dig two_tunnels() {
  std::vector<Vec3> centroid;
  std::vector<std::int32_t> frame;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double angle = 35 * pi / 180;
  const Eigen::Vector3d start_a(0.010, 0.010, 0.060), dir_a(std::cos(angle), 0, -std::sin(angle));
  const Eigen::Vector3d start_b(0.080, 0.080, 0.060), dir_b(0, 0, -1);
  for (const auto& [start, dir] : {std::pair{start_a, dir_a}, std::pair{start_b, dir_b}})
    add_tube(centroid, frame, start, dir, 0.040, 400, 0.003, rng,  // 40 mm long, 8 mm a frame
             [](double s) { return 1 + static_cast<int>(s / 0.008); });
  for (int i = 0; i < 300; ++i) {  // kept grains, away from both tunnels
    centroid.push_back({0.05 + 0.01 * u(rng), 0.05 + 0.01 * u(rng), 0.03 + 0.01 * u(rng)});
    frame.push_back(-1);
  }
  return dig_of(centroid, frame, 5);
}

TEST(TunnelDetection, FindsSeparateStraightTunnelsWithTheirAngles) {
  const Dig d = two_tunnels();
  DetectionReport report;
  // No sand above these tunnels: every removed grain would be the top of its column, so
  // the surface-clearing layer is switched off here (SurfaceLayerIsClearingNotTunnel).
  TunnelParameters p;
  p.surface_layer_mm = 0;
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p, &report);
  EXPECT_EQ(report.removed_grains, 800u);
  ASSERT_EQ(tunnels.size(), 2u);
  const double expected[2] = {35 * pi / 180, pi / 2};
  for (std::size_t t = 0; t < 2; ++t) {
    const Tunnel& tunnel = tunnels[t];
    ASSERT_EQ(tunnel.samples.size(), 300u);
    EXPECT_NEAR(tunnel.samples.back().arc_length, 0.040, 0.006);
    EXPECT_GT(tunnel.samples.front().position[2], tunnel.samples.back().position[2]);  // mouth up
    double angle = 0;
    for (std::size_t i = 30; i < 270; ++i)
      angle += tunnel.samples[i].digging_angle;
    EXPECT_NEAR(angle / 240, expected[t], 3 * pi / 180) << "tunnel " << t;
    // The hull of centroids in a tube of radius 3 mm: between 2 and 3 mm.
    const double r = tunnel.samples[150].radius;
    EXPECT_GT(r, 0.0018);
    EXPECT_LT(r, 0.0031);
    EXPECT_EQ(tunnel.surface_offsets.size(), d.excavation.frame_indices.size() + 1);
  }
}

// A V of two straight tubes of radius 2.5 mm, `count` grains each: `arm` (m) down at
// `angle` from (20, 50, 60) mm over frames 1–3, then as far back up at `angle` from that
// bottom over frames 4–6, a frame every `per_frame` (m) of arm.
Dig v_dig(double angle, double arm, int count, double per_frame, std::uint64_t seed) {
  std::vector<Vec3> centroid;
  std::vector<std::int32_t> frame;
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d start_a(0.020, 0.050, 0.060), dir_a(std::cos(angle), 0, -std::sin(angle));
  const Eigen::Vector3d start_b = start_a + arm * dir_a, dir_b(std::cos(angle), 0, std::sin(angle));
  add_tube(centroid, frame, start_a, dir_a, arm, count, 0.0025, rng,
           [&](double s) { return 1 + static_cast<int>(s / per_frame); });
  add_tube(centroid, frame, start_b, dir_b, arm, count, 0.0025, rng,
           [&](double s) { return 4 + static_cast<int>(s / per_frame); });
  return dig_of(centroid, frame, 6);
}

TEST(TunnelDetection, ADigThatClimbsBackToTheSurfaceIsTwoTunnelsFromIt) {
  // Removals that run 35 mm down at 40° over frames 1–3, then from that bottom 35 mm back
  // up at 40° to the surface over frames 4–6: one track whose centreline is a V. Ants dig
  // down, so these are two tunnels from their own mouths that meet at the bottom.
  const double angle = 40 * pi / 180;
  const Dig d = v_dig(angle, 0.035, 350, 0.0117, 11);
  TunnelParameters p;
  p.surface_layer_mm = 0;
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
  ASSERT_EQ(tunnels.size(), 2u);
  for (const Tunnel& t : tunnels) {
    // Each from its own mouth down, at its angle; neither climbs out through the other.
    EXPECT_GT(t.samples.front().position[2], 0.055);
    EXPECT_LT(t.samples.back().position[2], 0.045);
    EXPECT_NEAR(t.samples.back().arc_length, 0.035, 0.007);
    double angle_sum = 0;
    for (std::size_t i = 30; i < 270; ++i)
      angle_sum += t.samples[i].digging_angle;
    EXPECT_NEAR(angle_sum / 240, angle, 4 * pi / 180);
  }
  EXPECT_LT(
      std::min(tunnels[0].samples.front().position[0], tunnels[1].samples.front().position[0]),
      0.03);
  EXPECT_GT(
      std::max(tunnels[0].samples.front().position[0], tunnels[1].samples.front().position[0]),
      0.07);
}

TEST(TunnelDetection, TwoTunnelsWhoseBottomsMeetAShallowWayDownAreCutApart) {
  // The V of the test above, but shallow: 28 mm arms at 37° meet 17 mm below the surface,
  // and the clusters' centres (a third of an arm each) climb 11 mm from the lowest (synthetic
  // demo seed 8's two tunnels met like this and came out as one V). A climb of
  // `tunnel.min_climb_mm` (10 mm) cuts it; with 15 mm it stays one tunnel.
  const Dig d = v_dig(37 * pi / 180, 0.028, 280, 0.0094, 13);
  TunnelParameters p;
  p.surface_layer_mm = 0;
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
  ASSERT_EQ(tunnels.size(), 2u);
  for (const Tunnel& t : tunnels) {
    EXPECT_GT(t.samples.front().position[2], 0.056);  // from its own mouth
    EXPECT_LT(t.samples.back().position[2], 0.048);   // down to the bottom
    EXPECT_NEAR(t.samples.back().arc_length, 0.028, 0.007);
  }
  p.min_climb_mm = 15;
  EXPECT_EQ(detect_tunnels(d.grains, d.excavation, p).size(), 1u);
}

TEST(TunnelDetection, ASecondTunnelFromANearbyMouthStartsAtItsOwnMouth) {
  // Tunnel A: 40 mm at 35° along +x over frames 1–5. Tunnel B: from a mouth 8 mm to the
  // side, 24 mm at 40° along +y over frames 3–5, close enough to A's first grains to join
  // its track. The tree links B's first node to A's top; B must still start at its own
  // first grains, not at A's mouth (which would bend its top over toward A, flat).
  std::vector<Vec3> centroid;
  std::vector<std::int32_t> frame;
  std::mt19937_64 rng(5);
  const double angle_a = 35 * pi / 180, angle_b = 40 * pi / 180;
  const Eigen::Vector3d start_a(0.030, 0.050, 0.060),
      dir_a(std::cos(angle_a), 0, -std::sin(angle_a));
  const Eigen::Vector3d start_b(0.030, 0.058, 0.060),
      dir_b(0, std::cos(angle_b), -std::sin(angle_b));
  add_tube(centroid, frame, start_a, dir_a, 0.040, 400, 0.0025, rng,
           [](double s) { return 1 + static_cast<int>(s / 0.008); });
  add_tube(centroid, frame, start_b, dir_b, 0.024, 240, 0.0025, rng,
           [](double s) { return 3 + static_cast<int>(s / 0.008); });
  const Dig d = dig_of(centroid, frame, 5);
  TunnelParameters p;
  p.surface_layer_mm = 0;
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
  ASSERT_EQ(tunnels.size(), 2u);
  const Tunnel& b = tunnels[0].samples.back().position[1] > tunnels[1].samples.back().position[1]
                        ? tunnels[0]
                        : tunnels[1];
  // B's first grains are centred 4 mm along it (y = 61 mm); A lies along y = 50 mm.
  EXPECT_GT(b.samples.front().position[1], 0.058);
  EXPECT_NEAR(b.samples.back().arc_length, 0.024, 0.006);
  double angle_sum = 0;
  for (std::size_t i = 0; i < 300; ++i)
    angle_sum += b.samples[i].digging_angle;
  EXPECT_NEAR(angle_sum / 300, angle_b, 4 * pi / 180);
}

TEST(TunnelDetection, SurfaceLayerIsClearingNotTunnel) {
  // A flat bed of kept grains with its top at z = 60 mm, a shallow scrape removed from the
  // top 3 mm over a wide area, and a vertical tunnel below it: the scrape is clearing.
  GrainTable g;
  Excavation e;
  std::vector<Vec3> c;
  std::vector<std::int32_t> f;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      c.push_back({0.0025 * i, 0.0025 * j, 0.060});  // the top layer: scraped
      f.push_back(1);
      c.push_back({0.0025 * i, 0.0025 * j, 0.050});  // below: kept
      f.push_back(-1);
    }
  for (int k = 0; k < 200; ++k) {  // the tunnel, under the middle
    c.push_back({0.05 + 0.002 * std::cos(k), 0.05 + 0.002 * std::sin(k), 0.054 - 0.0002 * k});
    f.push_back(2 + k / 50);
  }
  g.resize(c.size());
  for (std::size_t r = 0; r < c.size(); ++r) {
    g.id[r] = static_cast<std::uint32_t>(r + 1);
    g.centroid[r] = c[r];
  }
  for (int k = 0; k <= 5; ++k) {
    e.frame_indices.push_back(k);
    e.frame_times_minutes.push_back(10.0 * k);
  }
  e.removal_frame = f;
  e.moved.assign(c.size(), 0);
  DetectionReport report;
  const auto tunnels = detect_tunnels(g, e, {}, &report);
  EXPECT_EQ(report.surface_clearing, 1600u);
  ASSERT_EQ(tunnels.size(), 1u);
  EXPECT_GT(tunnels[0].samples[150].digging_angle, 80 * pi / 180);
}

// A bed of grains 2.2 mm apart (jittered by up to 0.3 mm) up to z = 60 mm, 32 grains in x,
// `columns` in y and 28 in z, over frames 0–`last_frame`; `frame_of(centroid)` says when
// each goes (−1 never).
template <typename FrameOf>
Dig grain_bed(int columns, std::uint64_t seed, FrameOf frame_of, int last_frame = 5) {
  std::vector<Vec3> centroid;
  std::vector<std::int32_t> frame;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.0003, 0.0003);
  const double spacing = 0.0022;
  for (int i = 0; i <= 31; ++i)
    for (int j = 0; j < columns; ++j)
      for (int k = 0; k <= 27; ++k) {
        const Eigen::Vector3d c(spacing * i + jitter(rng), spacing * j + jitter(rng),
                                0.060 - spacing * k + jitter(rng));
        centroid.push_back({c[0], c[1], c[2]});
        frame.push_back(frame_of(c));
      }
  return dig_of(centroid, frame, last_frame);
}

TEST(TunnelDetection, ATunnelCutByTheSurfaceLayerKeepsItsAngleAtTheTop) {
  // A bed of grains 2.2 mm apart up to z = 60 mm, and a straight tunnel of radius 3 mm dug
  // from the surface at 35° over five frames. The 3 mm surface layer takes the upper part
  // of the tunnel's first sections; what is left of them lies below the axis, which bends
  // a fit to their means flat at the top. Horizontal slabs below the cut are whole.
  const double angle = 35 * pi / 180, length = 0.050, radius = 0.003;
  const Eigen::Vector3d mouth(0.010, 0.015, 0.060), dir(std::cos(angle), 0, -std::sin(angle));
  const Dig d = grain_bed(14, 3, [&](const Eigen::Vector3d& c) {
    const double s = std::clamp((c - mouth).dot(dir), 0.0, length);
    return (c - mouth - s * dir).norm() <= radius ? 1 + static_cast<int>(s / 0.010) : -1;
  });
  DetectionReport report;
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, {}, &report);
  EXPECT_GT(report.surface_clearing, 0u);
  ASSERT_EQ(tunnels.size(), 1u);
  const Tunnel& t = tunnels[0];
  double top = 0, all = 0;
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    (i < t.samples.size() / 4 ? top : all) += t.samples[i].digging_angle;
  }
  const double quarter = double(t.samples.size() / 4);
  EXPECT_NEAR(top / quarter, angle, 3 * pi / 180);
  EXPECT_NEAR(all / (double(t.samples.size()) - quarter), angle, 3 * pi / 180);
  // It starts just below the cut, on the axis.
  const Vec3& first = t.samples.front().position;
  const Eigen::Vector3d x(first[0], first[1], first[2]);
  const double s = std::clamp((x - mouth).dot(dir), 0.0, length);
  EXPECT_LT((x - mouth - s * dir).norm(), 0.001);
  EXPECT_GT(first[2], 0.060 - 0.003 - 0.004);
}

TEST(TunnelDetection, TheWallRadiusOfAStraightTubeIsItsRadiusEvenWithFewKeptGrains) {
  // The tube of the test above: grains within 3 mm of the axis are removed. The sections'
  // hull lies inside the outermost removed centroids, below R; the wall between the removed
  // grains and the kept ones stands at R. A table that holds only one kept grain in eight
  // (as the authors' public data holds one in seven) counts each of them eight times.
  const double angle = 35 * pi / 180, length = 0.050, radius = 0.003;
  const Eigen::Vector3d mouth(0.010, 0.015, 0.060), dir(std::cos(angle), 0, -std::sin(angle));
  const auto frame_of = [&](const Eigen::Vector3d& c) {
    const double s = std::clamp((c - mouth).dot(dir), 0.0, length);
    return (c - mouth - s * dir).norm() <= radius ? 1 + static_cast<int>(s / 0.010) : -1;
  };
  const Dig full = grain_bed(14, 3, frame_of);
  const Dig sparse = [&] {  // every grain removed, and one kept grain in eight at random
    std::mt19937_64 rng(17);
    std::bernoulli_distribution keep(1.0 / 8);
    std::vector<Vec3> centroid;
    std::vector<std::int32_t> frame;
    for (std::size_t r = 0; r < full.grains.size(); ++r)
      if (const bool kept = keep(rng); full.excavation.removal_frame[r] >= 0 || kept) {
        centroid.push_back(full.grains.centroid[r]);
        frame.push_back(full.excavation.removal_frame[r]);
      }
    return dig_of(centroid, frame, 5);
  }();
  EXPECT_NEAR(DugSpace(full.grains, full.excavation).kept_grain_weight(), 1, 0.2);
  EXPECT_NEAR(DugSpace(sparse.grains, sparse.excavation).kept_grain_weight(), 8, 2);
  // The mean wall and hull radii away from both ends: the surface layer cuts the top, and
  // the last sections hold the tunnel's rounded end.
  const auto radii = [](const Dig& d, double kept_grain_weight) {
    TunnelParameters p;
    p.kept_grain_weight = kept_grain_weight;
    const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
    EXPECT_EQ(tunnels.size(), 1u);
    double wall = 0, hull = 0;
    std::size_t sections = 0;
    if (tunnels.empty())
      return std::pair{wall, hull};
    const Tunnel& t = tunnels[0];
    for (std::size_t i = t.samples.size() / 4; i < t.samples.size() * 3 / 4; ++i) {
      EXPECT_GT(t.samples[i].wall_radius, 0) << "sample " << i;
      wall += t.samples[i].wall_radius;
      hull += t.samples[i].radius;
      ++sections;
    }
    return std::pair{wall / double(sections), hull / double(sections)};
  };
  const auto [full_wall, full_hull] = radii(full, 0);
  const auto [sparse_wall, sparse_hull] = radii(sparse, 0);
  EXPECT_NEAR(full_wall, radius, 0.05 * radius);
  EXPECT_LT(full_hull, 0.85 * radius);
  // Sparse, some sections have no kept grain near the wall, which then stands a margin
  // beyond the outermost removed grain: 3.30 mm here (3.34 mm counting each kept grain once).
  EXPECT_NEAR(sparse_wall, radius, 0.12 * radius);
  EXPECT_LT(sparse_hull, 0.85 * radius);
}

// A tunnel of two straight pieces of radius 3 mm in the grain bed: 24 mm at a digging angle
// of 30° along x, then 24 mm at 48° turned 30° toward y (the pieces meet at 29°).
struct BentTube {
  std::vector<Eigen::Vector3d> corners;
  double angles[2] = {30 * pi / 180, 48 * pi / 180};
  double radius = 0.003;
  BentTube() {
    const Eigen::Vector3d a(0.008, 0.012, 0.055);
    const Eigen::Vector3d d1(std::cos(angles[0]), 0, -std::sin(angles[0]));
    const Eigen::Vector3d d2(std::cos(angles[1]) * std::cos(pi / 6),
                             std::cos(angles[1]) * std::sin(pi / 6), -std::sin(angles[1]));
    corners = {a, a + 0.024 * d1, a + 0.024 * d1 + 0.024 * d2};
  }
  // Distance from the axis, and the arc length of the nearest axis point.
  [[nodiscard]] std::pair<double, double> locate(const Eigen::Vector3d& x) const {
    double best = std::numeric_limits<double>::infinity(), at = 0;
    for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
      const Eigen::Vector3d ab = corners[k + 1] - corners[k];
      const double t = std::clamp((x - corners[k]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      if (const double d = (x - corners[k] - t * ab).norm(); d < best)
        best = d, at = 0.024 * (double(k) + t);
    }
    return {best, at};
  }
  [[nodiscard]] Dig dig() const {
    return grain_bed(14, 11, [&](const Eigen::Vector3d& c) {
      const auto [d, s] = locate(c);
      return d <= radius ? 1 + static_cast<int>(s / 0.010) : -1;
    });
  }
  // Mean |digging angle error| (rad) over the curve's samples more than `keep_off` (m) of
  // arc length from its ends and from the corner.
  [[nodiscard]] double angle_error(const std::vector<Vec3>& knots, double keep_off) const {
    double sum = 0;
    int count = 0;
    for (const TunnelSample& s : sample_by_arc_length(knots, 300)) {
      const auto [d, at] = locate(Eigen::Vector3d(s.position[0], s.position[1], s.position[2]));
      if (at < keep_off || std::abs(at - 0.024) < keep_off || at > 0.048 - keep_off)
        continue;
      sum += std::abs(s.digging_angle - angles[at < 0.024 ? 0 : 1]);
      ++count;
    }
    return count > 0 ? sum / count : std::numeric_limits<double>::infinity();
  }
};

// A first fit's curve for the bent tube: the axis with a lateral wiggle of 0.35 mm (the
// scatter of the removed centroids leaves such wiggles), as a spline of 10 knots.
std::vector<Vec3> wiggly_curve(const BentTube& tube) {
  std::vector<Vec3> points;
  for (int i = 0; i <= 96; ++i) {
    const double s = 0.048 * i / 96;
    const std::size_t k = s < 0.024 ? 0 : 1;
    const Eigen::Vector3d ab = (tube.corners[k + 1] - tube.corners[k]).normalized();
    const Eigen::Vector3d side = ab.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d up = side.cross(ab);
    const Eigen::Vector3d x = tube.corners[k] + (s - 0.024 * double(k)) * ab +
                              0.00035 * std::sin(2 * pi * s / 0.016) * (side + up);
    points.push_back({x[0], x[1], x[2]});
  }
  return fit_spline(points, 10);
}

// The dig's removed and kept centroids.
std::pair<std::vector<Vec3>, std::vector<Vec3>> removed_and_kept(const Dig& d) {
  std::pair<std::vector<Vec3>, std::vector<Vec3>> out;
  for (std::size_t r = 0; r < d.grains.size(); ++r)
    (d.excavation.removal_frame[r] >= 0 ? out.first : out.second).push_back(d.grains.centroid[r]);
  return out;
}

TEST(WallFit, StraightPiecesFindTheAnglesOfABentTube) {
  const BentTube tube;
  auto [inside, outside] = removed_and_kept(tube.dig());
  const std::vector<Vec3> start = wiggly_curve(tube);
  const double keep_off = 0.006;
  const double before = tube.angle_error(start, keep_off);
  EXPECT_GT(before, 2.5 * pi / 180);  // the wiggle the fit has to take out
  const WallFit fit = fit_straight_walls(start, inside, outside, {});
  ASSERT_GE(fit.knots.size(), 4u);
  EXPECT_EQ(fit.corners.size(), 3u);
  EXPECT_LT(tube.angle_error(fit.knots, keep_off), 1.5 * pi / 180);
  EXPECT_NEAR(fit.radius, tube.radius, 0.1 * tube.radius);
  for (const Vec3& c : fit.corners) {
    const auto [off_axis, at] = tube.locate(Eigen::Vector3d(c[0], c[1], c[2]));
    EXPECT_LT(off_axis, 0.001);
  }
  // About one knot per 2.5 mm of the 48 mm.
  EXPECT_NEAR(double(fit.knots.size()), 48.0 / 2.5 + 1, 1.5);
}

TEST(WallFit, DoesNotDependOnTheGrainsOrderAndNeedsBothKinds) {
  const BentTube tube;
  auto [inside, outside] = removed_and_kept(tube.dig());
  const std::vector<Vec3> start = wiggly_curve(tube);
  const WallFit a = fit_straight_walls(start, inside, outside, {});
  std::reverse(inside.begin(), inside.end());
  std::mt19937_64 rng(3);
  std::shuffle(outside.begin(), outside.end(), rng);
  const WallFit b = fit_straight_walls(start, inside, outside, {});
  EXPECT_EQ(a.knots, b.knots);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_TRUE(fit_straight_walls(start, inside, {}, {}).knots.empty());
  EXPECT_TRUE(fit_straight_walls(start, {}, outside, {}).knots.empty());
}

TEST(WallFit, PointsAlongAPolylineAreEvenInArcLength) {
  const std::vector<Vec3> corners{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 2}};
  const std::vector<Vec3> points = points_along(corners, 9);  // 4 apart: every 0.5
  const std::vector<Vec3> expected{{0, 0, 0},   {0.5, 0, 0}, {1, 0, 0},   {1, 0.5, 0}, {1, 1, 0},
                                   {1, 1, 0.5}, {1, 1, 1},   {1, 1, 1.5}, {1, 1, 2}};
  ASSERT_EQ(points.size(), expected.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(points[i][c], expected[i][c], 1e-12) << "point " << i;
}

TEST(TunnelDetection, TheWallFitStraightensABentTunnelsPieces) {
  // The bent tube dug over five frames: the detection's first fit through its centroids
  // wanders by a few degrees along each piece, the refit against the walls does not.
  const BentTube tube;
  const Dig d = tube.dig();
  TunnelParameters without;
  without.wall_fit_tolerance_mm = 0;
  const std::vector<Tunnel> first = detect_tunnels(d.grains, d.excavation, without);
  const std::vector<Tunnel> refitted = detect_tunnels(d.grains, d.excavation, {});
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(refitted.size(), 1u);
  const double keep_off = 0.006;
  const double before = tube.angle_error(first[0].knots, keep_off);
  const double after = tube.angle_error(refitted[0].knots, keep_off);
  EXPECT_LT(after, 1.5 * pi / 180);
  EXPECT_LT(after, before);
  EXPECT_GT(refitted[0].knots.size(), first[0].knots.size());
}

TEST(TunnelDetection, ATableWithFewKeptGrainsKeepsTheFirstFit) {
  // A table said to keep one kept grain in eight (tunnel.kept_grain_weight 8, or estimated
  // so): its walls have gaps the pieces slide through, so the refit is not made. The bent
  // tube's whole table, declared so, keeps the first fit; declared whole, it is refitted.
  const BentTube tube;
  const Dig d = tube.dig();
  TunnelParameters without, sparse, whole;
  without.wall_fit_tolerance_mm = 0;
  sparse.kept_grain_weight = 8;
  whole.kept_grain_weight = 1;
  const std::vector<Tunnel> first = detect_tunnels(d.grains, d.excavation, without);
  const std::vector<Tunnel> as_sparse = detect_tunnels(d.grains, d.excavation, sparse);
  const std::vector<Tunnel> as_whole = detect_tunnels(d.grains, d.excavation, whole);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(as_sparse.size(), 1u);
  ASSERT_EQ(as_whole.size(), 1u);
  EXPECT_EQ(as_sparse[0].knots, first[0].knots);
  EXPECT_NE(as_whole[0].knots, first[0].knots);
}

TEST(TubeRadius, TwoTubesSideBySideEachGiveTheirRadius) {
  // Two straight tubes of radius 3 mm at 35°, their axes 8 mm apart (the walls 2 mm), in a
  // grain bed; their tunnels' curves are the axes. Each removed grain counts for the curve
  // nearest it, so each tube's wall stands at its radius; given one curve alone, the other
  // tube's grains count for it and push its wall out.
  const double angle = 35 * pi / 180, length = 0.045, radius = 0.003;
  const Eigen::Vector3d dir(std::cos(angle), 0, -std::sin(angle));
  const Eigen::Vector3d mouths[2] = {{0.008, 0.011, 0.054}, {0.008, 0.019, 0.054}};
  const Dig d = grain_bed(14, 9, [&](const Eigen::Vector3d& c) {
    for (const Eigen::Vector3d& m : mouths) {
      const double s = std::clamp((c - m).dot(dir), 0.0, length);
      if ((c - m - s * dir).norm() <= radius)
        return 1 + static_cast<int>(s / 0.010);
    }
    return -1;
  });
  std::vector<Tunnel> tunnels(2);
  for (int k = 0; k < 2; ++k) {
    std::vector<Vec3> knots;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d x = mouths[k] + length * i / 3.0 * dir;
      knots.push_back({x[0], x[1], x[2]});
    }
    tunnels[k].id = k + 1;
    tunnels[k].knots = knots;
    tunnels[k].samples = sample_by_arc_length(knots, 300);
  }
  const std::vector<double> both = tube_radii(tunnels, d.grains, d.excavation, {});
  ASSERT_EQ(both.size(), 2u);
  for (const double r : both)
    EXPECT_NEAR(r, radius, 0.07 * radius);
  const std::vector<double> alone =
      tube_radii(std::span<const Tunnel>(tunnels.data(), 1), d.grains, d.excavation, {});
  EXPECT_GT(alone[0], 1.2 * radius);
  EXPECT_TRUE(tube_radii({}, d.grains, d.excavation, {}).empty());
}

TEST(TunnelDetection, TwoTunnelsDugSideBySideAreNotOneCluster) {
  // A bed of grains 2.2 mm apart, and two straight tunnels of radius 3 mm dug from the
  // surface at 35° over the same five frames, from mouths 14 mm apart, converging until
  // their axes are 8 mm apart at the bottom. Their removed grains there come within 2 mm
  // of each other, well inside the 7 mm cluster link, but a wall of grains that are never
  // removed stands between them.
  const double angle = 35 * pi / 180, length = 0.050, radius = 0.003;
  const Eigen::Vector3d mouths[2] = {{0.010, 0.011, 0.060}, {0.010, 0.025, 0.060}};
  const Eigen::Vector3d dirs[2] = {
      {std::cos(angle), 0, -std::sin(angle)},
      Eigen::Vector3d(std::cos(angle), -0.006 / length, -std::sin(angle)).normalized()};
  const auto axis_distance = [&](const Eigen::Vector3d& c, int t) {
    const double s = std::clamp((c - mouths[t]).dot(dirs[t]), 0.0, length);
    return std::pair{(c - mouths[t] - s * dirs[t]).norm(), s};
  };
  const Dig d = grain_bed(15, 5, [&](const Eigen::Vector3d& c) {
    std::int32_t f = -1;
    for (int t = 0; t < 2; ++t)
      if (const auto [distance, s] = axis_distance(c, t); distance <= radius)
        f = 1 + static_cast<int>(s / 0.010);
    return f;
  });
  const std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, {});
  ASSERT_EQ(tunnels.size(), 2u);
  bool seen[2] = {false, false};
  for (const Tunnel& t : tunnels) {
    // Each runs along one of the axes, the whole way.
    const Vec3& mid = t.samples[t.samples.size() / 2].position;
    const Eigen::Vector3d m(mid[0], mid[1], mid[2]);
    const int which = axis_distance(m, 0).first < axis_distance(m, 1).first ? 0 : 1;
    seen[which] = true;
    double squares = 0, angles = 0;
    for (const TunnelSample& s : t.samples) {
      const Eigen::Vector3d x(s.position[0], s.position[1], s.position[2]);
      squares += std::pow(axis_distance(x, which).first, 2);
      angles += s.digging_angle;
    }
    const auto n = double(t.samples.size());
    EXPECT_LT(std::sqrt(squares / n), 0.001) << "tunnel " << which;
    EXPECT_NEAR(angles / n, std::asin(-dirs[which][2]), 3 * pi / 180) << "tunnel " << which;
    EXPECT_GT(t.samples.back().arc_length, 0.040) << "tunnel " << which;
    // The sections see only their own tunnel: the other one's grains, within the 9.2 mm
    // reach of a section where the two converge, lie behind the wall.
    double moment = 0, hull = 0, most = 0;
    std::size_t sections = 0;
    for (std::size_t i = t.samples.size() / 2; i < t.samples.size() * 9 / 10; ++i) {
      moment += t.samples[i].moment_radius;
      hull += t.samples[i].radius;
      most = std::max(most, t.samples[i].radius);
      ++sections;
    }
    EXPECT_NEAR(moment / double(sections), radius, 0.15 * radius) << "tunnel " << which;
    EXPECT_LT(most, radius) << "tunnel " << which;
  }
  EXPECT_TRUE(seen[0] && seen[1]);
}

// Two straight tubes of radius `radius` from `mouths` along unit `dirs` for `length` (m),
// dug 6 mm a frame over frames 1–10 (a grain in both goes with the earlier frame).
struct TwoTubes {
  Eigen::Vector3d mouths[2], dirs[2];
  double length = 0, radius = 0;
  // Distance of c from tube t's axis, and how far along it.
  [[nodiscard]] std::pair<double, double> axis_distance(const Eigen::Vector3d& c, int t) const {
    const double s = std::clamp((c - mouths[t]).dot(dirs[t]), 0.0, length);
    return {(c - mouths[t] - s * dirs[t]).norm(), s};
  }
  [[nodiscard]] Dig dig(int columns, std::uint64_t seed) const {
    return grain_bed(
        columns, seed,
        [&](const Eigen::Vector3d& c) {
          std::int32_t f = -1;
          for (int t = 0; t < 2; ++t)
            if (const auto [distance, s] = axis_distance(c, t); distance <= radius) {
              const auto at = std::min(10, 1 + static_cast<int>(s / 0.006));
              f = f < 0 ? at : std::min(f, at);
            }
          return f;
        },
        10);
  }
  // Two tunnels, each along one tube the whole way (the far ends tell them apart): within
  // `rms` (m) of its axis, at least `min_length` long, and where `angle` is positive its
  // mean digging angle within 3° of it.
  void expect_each_along_its_axis(const std::vector<Tunnel>& tunnels, double rms, double min_length,
                                  double angle = 0) const {
    ASSERT_EQ(tunnels.size(), 2u);
    bool seen[2] = {false, false};
    for (const Tunnel& t : tunnels) {
      const Vec3& end = t.samples.back().position;
      const Eigen::Vector3d e(end[0], end[1], end[2]);
      const int which = axis_distance(e, 0).first < axis_distance(e, 1).first ? 0 : 1;
      seen[which] = true;
      double squares = 0, angles = 0;
      for (const TunnelSample& s : t.samples) {
        const Eigen::Vector3d x(s.position[0], s.position[1], s.position[2]);
        squares += std::pow(axis_distance(x, which).first, 2);
        angles += s.digging_angle;
      }
      const auto n = double(t.samples.size());
      EXPECT_LT(std::sqrt(squares / n), rms) << "tunnel " << which;
      EXPECT_GT(t.samples.back().arc_length, min_length) << "tunnel " << which;
      if (angle > 0) {
        EXPECT_NEAR(angles / n, angle, 3 * pi / 180) << "tunnel " << which;
      }
    }
    EXPECT_TRUE(seen[0] && seen[1]);
  }
};

TEST(TunnelDetection, ATunnelThatMeetsAnothersFrontAndGoesOnIsOneTunnel) {
  // Two straight tunnels of radius 3 mm dug at 35° from mouths 25 mm apart, 6 mm a frame
  // over frames 1–10: P toward +x, Q toward +x and −y, so that both fronts reach the same
  // place M, 27 mm along each, in frame 5. That frame's removals there are one cluster,
  // which goes to one of the two tracks, and Q's next ones go on from it: Q's lower part is
  // a branch of P's track, its upper part a track of its own that ends short of M (12 mm
  // here, its last clusters having gone to P's track too). Without joining the two, three
  // tunnels come out.
  const double angle = 35 * pi / 180, meet = 0.027;
  const Eigen::Vector3d p_dir(std::cos(angle), 0, -std::sin(angle));
  const Eigen::Vector3d q_dir(std::cos(angle) * 0.5, -std::cos(angle) * std::sqrt(0.75),
                              -std::sin(angle));
  const Eigen::Vector3d p_mouth(0.008, 0.027, 0.060);
  const Eigen::Vector3d m = p_mouth + meet * p_dir;
  const TwoTubes tubes{{p_mouth, m - meet * q_dir}, {p_dir, q_dir}, 0.060, 0.003};
  ASSERT_GT((tubes.mouths[1] - tubes.mouths[0]).norm(), 0.020);
  const Dig d = tubes.dig(25, 9);
  tubes.expect_each_along_its_axis(detect_tunnels(d.grains, d.excavation, {}), 0.0012, 0.045);
}

TEST(TunnelDetection, TwoTunnelsThatCrossAtAShallowAngleInTheSameFramesAreEachFollowed) {
  // Two straight tunnels of radius 3 mm dug at 35° over frames 1–10, 6 mm a frame, their
  // headings 15° either side of +x so that they cross at M, 27 mm along each, in frame 5.
  // Their axes are within 7 mm of each other for 16 mm either side of M: for about five
  // frames both fronts' removals are one group of grains. Each group is split between the
  // two tracks where their fronts were heading. Taken whole by one track (as before that
  // rule), they came out as one tunnel that switches from one axis to the other at M
  // (2.8 mm RMS from either) and an 8 mm stub.
  const double angle = 35 * pi / 180, turn = 15 * pi / 180, meet = 0.027;
  const Eigen::Vector3d dirs[2] = {
      {std::cos(angle) * std::cos(turn), std::cos(angle) * std::sin(turn), -std::sin(angle)},
      {std::cos(angle) * std::cos(turn), -std::cos(angle) * std::sin(turn), -std::sin(angle)}};
  const Eigen::Vector3d m(0.008 + meet * dirs[0][0], 0.015, 0.060 + meet * dirs[0][2]);
  const TwoTubes tubes{{m - meet * dirs[0], m - meet * dirs[1]}, {dirs[0], dirs[1]}, 0.060, 0.003};
  const Dig d = tubes.dig(14, 11);
  tubes.expect_each_along_its_axis(detect_tunnels(d.grains, d.excavation, {}), 0.0012, 0.045,
                                   angle);
}

TEST(TunnelDetection, DoesNotDependOnRowOrder) {
  Dig d = two_tunnels();
  TunnelParameters p;
  p.surface_layer_mm = 0;
  const auto first = detect_tunnels(d.grains, d.excavation, p);
  // Reverse the rows.
  Dig r = d;
  const std::size_t n = d.grains.size();
  for (std::size_t i = 0; i < n; ++i) {
    r.grains.id[i] = d.grains.id[n - 1 - i];
    r.grains.centroid[i] = d.grains.centroid[n - 1 - i];
    r.excavation.removal_frame[i] = d.excavation.removal_frame[n - 1 - i];
  }
  const auto second = detect_tunnels(r.grains, r.excavation, p);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t t = 0; t < first.size(); ++t)
    EXPECT_EQ(first[t].knots, second[t].knots);
}

TEST(TunnelDetection, AKnotEditReDerivesTheTunnel) {
  const Dig d = two_tunnels();
  TunnelParameters p;
  p.surface_layer_mm = 0;
  std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
  ASSERT_FALSE(tunnels.empty());
  Tunnel edited = tunnels[0];
  edited.knots[1][2] += 0.002;
  derive_tunnel(edited, d.grains, d.excavation, p);
  EXPECT_NE(edited.samples[20].position, tunnels[0].samples[20].position);
  EXPECT_EQ(edited.samples.size(), 300u);
}

TEST(KnotEdit, InsertThenDeleteRestoresTheTunnelExactlyAndRefusalsChangeNothing) {
  const Dig d = two_tunnels();
  TunnelParameters p;
  p.surface_layer_mm = 0;
  std::vector<Tunnel> tunnels = detect_tunnels(d.grains, d.excavation, p);
  ASSERT_FALSE(tunnels.empty());
  const Tunnel original = tunnels[0];
  Tunnel t = original;
  const Vec3 on_curve = t.samples[120].position;
  const double at = nearest_parameter(t.knots, on_curve);
  const std::size_t index = knot_insertion_index(t.knots.size(), at);
  apply_knot_edit(t, {KnotEdit::Kind::insert, index, on_curve}, d.grains, d.excavation, p);
  EXPECT_EQ(t.knots.size(), original.knots.size() + 1);
  EXPECT_EQ(t.knots[index], on_curve);
  apply_knot_edit(t, {KnotEdit::Kind::remove, index, {}}, d.grains, d.excavation, p);
  EXPECT_EQ(t, original);

  apply_knot_edit(t, {KnotEdit::Kind::move, 1, {0.01, 0.01, 0.02}}, d.grains, d.excavation, p);
  EXPECT_EQ(t.knots[1], (Vec3{0.01, 0.01, 0.02}));
  EXPECT_NE(t.samples, original.samples);

  Tunnel before = t;
  EXPECT_THROW(apply_knot_edit(t, {KnotEdit::Kind::move, t.knots.size(), {0, 0, 0}}, d.grains,
                               d.excavation, p),
               ParameterError);
  EXPECT_THROW(apply_knot_edit(t, {KnotEdit::Kind::move, 0, {0, std::nan(""), 0}}, d.grains,
                               d.excavation, p),
               ParameterError);
  apply_knot_edit(t, {KnotEdit::Kind::lock, 0, {}}, d.grains, d.excavation, p);
  before.locked = true;
  EXPECT_EQ(t, before);
  EXPECT_THROW(apply_knot_edit(t, {KnotEdit::Kind::remove, 0, {}}, d.grains, d.excavation, p),
               ParameterError);
  EXPECT_EQ(t, before);
  apply_knot_edit(t, {KnotEdit::Kind::unlock, 0, {}}, d.grains, d.excavation, p);
  while (t.knots.size() > 4) {
    apply_knot_edit(t, {KnotEdit::Kind::remove, 0, {}}, d.grains, d.excavation, p);
  }
  const Tunnel four = t;
  EXPECT_THROW(apply_knot_edit(t, {KnotEdit::Kind::remove, 0, {}}, d.grains, d.excavation, p),
               ParameterError);
  EXPECT_EQ(t, four);
  // A hand edit restamps the tunnels stage once, keeping its inputs.
  Project project;
  project.set_provenance(make_provenance("tunnels", project.parameters, {"stage:track"}));
  record_hand_edit(project);
  record_hand_edit(project);
  EXPECT_EQ(project.provenance_of("tunnels")->inputs,
            (std::vector<std::string>{"stage:track", "hand-edited knots"}));
}

TEST(KnotEdit, NearestParameterFindsTheCurvePointAndInsertionFollowsTheSpan) {
  const std::vector<Vec3> knots{{0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 1},
                                {4, 0, 1}, {5, 0, 0}, {6, 1, 0}};
  for (const double t : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    EXPECT_NEAR(nearest_parameter(knots, evaluate_spline(knots, t).position), t, 1e-7) << t;
  }
  // A point off the curve: the foot of the perpendicular, where the tangent is normal to
  // the offset.
  const CurvePoint c = evaluate_spline(knots, 0.4);
  const Vec3 off{c.position[0] - 0.05 * c.derivative[1], c.position[1] + 0.05 * c.derivative[0],
                 c.position[2]};
  const double t = nearest_parameter(knots, off);
  const CurvePoint foot = evaluate_spline(knots, t);
  const double along = (off[0] - foot.position[0]) * foot.derivative[0] +
                       (off[1] - foot.position[1]) * foot.derivative[1] +
                       (off[2] - foot.position[2]) * foot.derivative[2];
  EXPECT_NEAR(along, 0, 1e-6);
  EXPECT_NEAR(t, 0.4, 0.02);
  // 7 knots: 4 spans, span j is weighted most by knots j+1 and j+2.
  EXPECT_EQ(knot_insertion_index(7, 0.1), 2u);
  EXPECT_EQ(knot_insertion_index(7, 0.6), 4u);
  EXPECT_EQ(knot_insertion_index(7, 1.0), 5u);
  EXPECT_EQ(knot_insertion_index(4, 0.5), 2u);
}

}  // namespace
}  // namespace burrow::tunnel

#include "burrow/tunnel/statistics.h"
#include "burrow/tunnel/straight_segments.h"

namespace burrow::tunnel {
namespace {

TEST(CrossSection, MomentRadiusOfUniformDiscPointsIsTheRadiusEvenWhenFew) {
  // Many points: the moment radius and the hull radius both give R.
  const double r = 1.4;
  std::vector<Point2> dense;
  for (int i = -100; i <= 100; ++i)
    for (int j = -100; j <= 100; ++j)
      if (i * i + j * j <= 100 * 100)
        dense.push_back({r * i / 100.0, r * j / 100.0});
  EXPECT_NEAR(planar_section(dense).moment_radius, r, 0.01 * r);
  // Three points at a time (a one-grain-wide tunnel): averaged over many draws the moment
  // radius stays near R (its square is unbiased) while the hull's falls far below it.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1, 1);
  double moment = 0, hull = 0;
  const int draws = 20000;
  for (int d = 0; d < draws; ++d) {
    std::vector<Point2> three;
    while (three.size() < 3) {
      const double x = unit(rng), y = unit(rng);
      if (x * x + y * y <= 1)
        three.push_back({r * x, r * y});
    }
    const CrossSection s = planar_section(three);
    moment += s.moment_radius * s.moment_radius;
    hull += s.radius;
  }
  EXPECT_NEAR(std::sqrt(moment / draws), r, 0.02 * r);
  EXPECT_LT(hull / draws, 0.6 * r);
}

std::vector<TunnelSample> polyline_samples(const std::vector<Eigen::Vector3d>& corners,
                                           int per_leg) {
  std::vector<TunnelSample> out;
  double s = 0;
  for (std::size_t c = 0; c + 1 < corners.size(); ++c)
    for (int i = (c == 0 ? 0 : 1); i <= per_leg; ++i) {
      const Eigen::Vector3d p = corners[c] + (corners[c + 1] - corners[c]) * (double(i) / per_leg);
      if (!out.empty())
        s += (p - Eigen::Vector3d(out.back().position[0], out.back().position[1],
                                  out.back().position[2]))
                 .norm();
      TunnelSample t;
      t.arc_length = s;
      t.position = {p.x(), p.y(), p.z()};
      out.push_back(t);
    }
  return out;
}

TEST(StraightSegments, ALineIsOneStretchAndABentPathTwoWithTheirAngles) {
  const double deg = pi / 180;
  // One stretch descending at 35°.
  const auto line =
      polyline_samples({{0, 0, 0}, {40 * std::cos(35 * deg), 0, -40 * std::sin(35 * deg)}}, 100);
  const auto one = straight_segments(line, 1e-3 * 40, 5);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].digging_angle, 35 * deg, 1e-9);
  // 30 mm at 30°, then 30 mm at 60° (m): two stretches, each with its angle, the cut at
  // the bend.
  const Eigen::Vector3d bend(0.03 * std::cos(30 * deg), 0, -0.03 * std::sin(30 * deg));
  const Eigen::Vector3d end =
      bend + Eigen::Vector3d(0, 0.03 * std::cos(60 * deg), -0.03 * std::sin(60 * deg));
  const auto bent = polyline_samples({{0, 0, 0}, bend, end}, 150);
  const auto two = straight_segments(bent, 0.5e-3, 5e-3);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NEAR(two[0].digging_angle, 30 * deg, 1e-6);
  EXPECT_NEAR(two[1].digging_angle, 60 * deg, 1e-6);
  EXPECT_NEAR(two[0].end_arc_length, 0.03, 1e-9);
  EXPECT_LT(two[0].max_deviation, 1e-9);
  // A wiggle shorter than min_length is merged away; a tolerance above the bend's
  // deviation keeps one stretch.
  EXPECT_EQ(straight_segments(bent, 0.5e-3, 0.04).size(), 1u);
  EXPECT_EQ(straight_segments(bent, 0.02, 5e-3).size(), 1u);
}

TEST(TunnelStatistics, DistributionsAndGrainSizeSelection) {
  const Distribution d = distribution({5, 1, 4, 2, 3, std::nan("")});
  EXPECT_EQ(d.count, 5u);
  EXPECT_DOUBLE_EQ(d.mean, 3);
  EXPECT_DOUBLE_EQ(d.median, 3);
  EXPECT_DOUBLE_EQ(d.p10, 1.4);  // NumPy: percentile([1..5], 10) = 1.4
  EXPECT_DOUBLE_EQ(d.p90, 4.6);
  // Removed grains all smaller than kept ones: D = 1, and p tiny; the same sizes: D = 0.
  Project p;
  p.grains.resize(40);
  p.excavation.removal_frame.assign(40, -1);
  for (std::size_t r = 0; r < 40; ++r) {
    p.grains.volume[r] = 1e-9 * double(1 + r);
    if (r < 10)
      p.excavation.removal_frame[r] = 1;
  }
  TunnelStatistics s = tunnel_statistics(p);
  EXPECT_TRUE(s.volumes_known);
  EXPECT_EQ(s.removed, 10u);
  EXPECT_DOUBLE_EQ(s.volume_ks.statistic, 1.0);
  EXPECT_LT(s.volume_ks.p_value, 1e-6);
  EXPECT_TRUE(s.volume_ks.exact);
  // Interleaved: every fourth grain removed, sizes alike.
  for (std::size_t r = 0; r < 40; ++r)
    p.excavation.removal_frame[r] = r % 4 == 0 ? 1 : -1;
  s = tunnel_statistics(p);
  EXPECT_LT(s.volume_ks.statistic, 0.2);
  EXPECT_GT(s.volume_ks.p_value, 0.5);
  // Centroids only (imported removal data): no volumes, no test.
  std::fill(p.grains.volume.begin(), p.grains.volume.end(), 0.0);
  EXPECT_FALSE(tunnel_statistics(p).volumes_known);
}

}  // namespace
}  // namespace burrow::tunnel

#include "burrow/tunnel/wall_radius.h"

namespace burrow::tunnel {
namespace {

TEST(DugSpace, APointIsDugWhenItsNearestGrainWasRemoved) {
  // Random grains, a third removed, and query points inside and outside their bounding
  // box: the grid's answer is the brute-force nearest grain's.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 0.02);
  GrainTable grains;
  grains.resize(3000);
  Excavation excavation;
  for (std::size_t r = 0; r < grains.size(); ++r) {
    grains.id[r] = static_cast<std::uint32_t>(r + 1);
    grains.centroid[r] = {u(rng), u(rng), 0.5 * u(rng)};
    excavation.removal_frame.push_back(r % 3 == 0 ? 2 : -1);
  }
  const DugSpace dug(grains, excavation);
  std::uniform_real_distribution<double> around(-0.01, 0.03);
  int removed = 0;
  for (int q = 0; q < 2000; ++q) {
    const Vec3 x{around(rng), around(rng), around(rng)};
    std::size_t nearest = 0;
    for (std::size_t r = 1; r < grains.size(); ++r) {
      const auto d = [&](std::size_t k) {
        const Vec3& c = grains.centroid[k];
        return std::pow(c[0] - x[0], 2) + std::pow(c[1] - x[1], 2) + std::pow(c[2] - x[2], 2);
      };
      if (d(r) < d(nearest))
        nearest = r;
    }
    const bool expected = excavation.removal_frame[nearest] >= 0;
    removed += expected ? 1 : 0;
    ASSERT_EQ(dug.dug(x), expected) << "query " << q;
  }
  EXPECT_GT(removed, 300);  // both answers were tested
  EXPECT_LT(removed, 1700);
  // A line between two removed grains is dug only where no kept grain owns a point of it.
  GrainTable row;
  row.resize(3);
  Excavation dig;
  for (std::size_t r = 0; r < 3; ++r) {
    row.id[r] = static_cast<std::uint32_t>(r + 1);
    row.centroid[r] = {0.002 * double(r), 0, 0};
  }
  dig.removal_frame = {1, -1, 1};
  const Vec3 a{0, 0, 0}, b{0.004, 0, 0};
  EXPECT_FALSE(DugSpace(row, dig).line_is_dug(a, b, 0.0005));
  dig.removal_frame = {1, 3, 1};
  EXPECT_TRUE(DugSpace(row, dig).line_is_dug(a, b, 0.0005));
  // Grains on one plane, 20 cm across: a few cells a grain, not billions.
  GrainTable flat;
  flat.resize(4000);
  Excavation flat_dig;
  for (std::size_t r = 0; r < flat.size(); ++r) {
    flat.id[r] = static_cast<std::uint32_t>(r + 1);
    flat.centroid[r] = {0.2 * u(rng) / 0.02, 0.2 * u(rng) / 0.02, 0.01};
    flat_dig.removal_frame.push_back(r % 2 == 0 ? 1 : -1);
  }
  const DugSpace plane(flat, flat_dig);
  EXPECT_LE(plane.cell_count(), 8u * flat.size() + 64);
  const Vec3 x{0.1, 0.1, 0.01};
  std::size_t nearest = 0;
  for (std::size_t r = 1; r < flat.size(); ++r)
    if (std::hypot(flat.centroid[r][0] - x[0], flat.centroid[r][1] - x[1]) <
        std::hypot(flat.centroid[nearest][0] - x[0], flat.centroid[nearest][1] - x[1]))
      nearest = r;
  EXPECT_EQ(plane.dug(x), flat_dig.removal_frame[nearest] >= 0);
  flat.centroid[7][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DugSpace(flat, flat_dig), ParameterError);
}

TEST(DugSpace, KeptGrainWeightIsOneForAWholeTableAndTheThinningOtherwise) {
  // A cubic lattice 1 mm apart, its lower half removed. Whole, every ball about a grain
  // inside holds the same number of grains: the kept ones fall by exactly one for each
  // removed one more, and the weight is 1. Keeping one kept grain in w at random gives
  // about w. The rows' order changes nothing.
  const auto lattice = [](double keep_one_in) {
    std::mt19937_64 rng(23);
    std::bernoulli_distribution keep(1 / keep_one_in);
    std::vector<Vec3> centroid;
    std::vector<std::int32_t> frame;
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 30; ++j)
        for (int k = 0; k < 30; ++k) {
          const bool removed = k < 15;
          if (const bool kept = keep(rng); !removed && !kept)
            continue;
          centroid.push_back({0.001 * i, 0.001 * j, 0.001 * k});
          frame.push_back(removed ? 1 : -1);
        }
    return dig_of(centroid, frame, 1);
  };
  const Dig whole = lattice(1);
  // (Up to the grains at exactly the balls' radius, which rounding puts in or out.)
  EXPECT_NEAR(DugSpace(whole.grains, whole.excavation).kept_grain_weight(), 1, 0.02);
  for (const double w : {3.0, 7.0}) {
    const Dig thin = lattice(w);
    const double estimate = DugSpace(thin.grains, thin.excavation).kept_grain_weight();
    EXPECT_NEAR(estimate, w, 0.2 * w) << "one in " << w;
    Dig reversed = thin;
    const std::size_t n = thin.grains.size();
    for (std::size_t r = 0; r < n; ++r) {
      reversed.grains.centroid[r] = thin.grains.centroid[n - 1 - r];
      reversed.excavation.removal_frame[r] = thin.excavation.removal_frame[n - 1 - r];
    }
    EXPECT_EQ(DugSpace(reversed.grains, reversed.excavation).kept_grain_weight(), estimate);
  }
  // Fewer than two removed grains, or none kept: nothing to measure.
  const Dig one = dig_of({{0, 0, 0}, {0.001, 0, 0}, {0.002, 0, 0}}, {1, -1, -1}, 1);
  EXPECT_EQ(DugSpace(one.grains, one.excavation).kept_grain_weight(), 1);
  const Dig none = dig_of({{0, 0, 0}, {0.001, 0, 0}, {0.002, 0, 0}}, {1, 1, 1}, 1);
  EXPECT_EQ(DugSpace(none.grains, none.excavation).kept_grain_weight(), 1);
}

TEST(WallRadius, SeparatesTheRemovedFromTheKeptAtKnownRadii) {
  const std::vector<double> inside{1, 2, 3}, outside{4, 5};
  // The hinges meet at 3.5: 3 + 0.5 inside, 4 − 0.5 outside.
  EXPECT_NEAR(wall_radius(inside, outside, 0.5), 3.5, 1e-12);
  // Without a margin E is zero on all of [3, 4]: the middle.
  EXPECT_NEAR(wall_radius(inside, outside, 0), 3.5, 1e-12);
  // Mixed sets: removed at 4 beyond kept at 3. On [3, 4] E'/2 = −(4 − ρ) + w (ρ − 3).
  const std::vector<double> mixed_in{1, 4}, mixed_out{3};
  EXPECT_NEAR(wall_radius(mixed_in, mixed_out, 0), 3.5, 1e-12);
  EXPECT_NEAR(wall_radius(mixed_in, mixed_out, 0, 3), 3.25, 1e-12);
  // Either side empty: no wall.
  EXPECT_EQ(wall_radius(inside, {}, 0.5), 0);
  EXPECT_EQ(wall_radius({}, outside, 0.5), 0);
  // Random sets against a brute-force search over E, in any order.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> in, out;
    const int n_in = 1 + trial % 7, n_out = 1 + trial % 5;
    for (int i = 0; i < n_in; ++i)
      in.push_back(4 * u(rng));
    for (int i = 0; i < n_out; ++i)
      out.push_back(2 + 4 * u(rng));
    const double margin = 0.5 * u(rng), weight = 1 + 6 * u(rng);
    const auto energy = [&](double rho) {
      double e = 0;
      for (const double d : in)
        e += std::pow(std::max(0.0, d - rho + margin), 2);
      for (const double d : out)
        e += weight * std::pow(std::max(0.0, rho + margin - d), 2);
      return e;
    };
    const double rho = wall_radius(in, out, margin, weight);
    for (int k = 0; k <= 8000; ++k)
      ASSERT_LE(energy(rho), energy(0.001 * k) + 1e-12) << "trial " << trial << " rho " << rho;
    std::reverse(in.begin(), in.end());
    std::rotate(out.begin(), out.begin() + 1, out.end());
    ASSERT_NEAR(wall_radius(in, out, margin, weight), rho, 1e-12) << "trial " << trial;
  }
}

TEST(TunnelDetection, RefusesANonFiniteCentroidNamingTheGrain) {
  // Before any grid sees it (the surface layer's, the clusters'), with the grain's id.
  Dig d = two_tunnels();
  d.grains.centroid[41][2] = std::numeric_limits<double>::infinity();
  try {
    (void)detect_tunnels(d.grains, d.excavation, {});
    FAIL() << "no error";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("grain 42"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace burrow::tunnel
