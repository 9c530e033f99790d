// Geometry behind the movies and the repose validation, with known answers: the
// flythrough camera's parallel-transported up vector, the angle of repose of a synthetic
// cone of grains, and the simulated pile's physical properties.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "burrow/analysis/angle_of_repose.h"
#include "burrow/dem/pile.h"
#include "burrow/error.h"
#include "burrow/tunnel/camera_path.h"
#include "burrow/tunnel/spline.h"

namespace burrow {
namespace {

constexpr double pi = std::numbers::pi;

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(ParallelTransport, PlanarCurveKeepsThePlaneNormal) {
  // A circle in the x–z plane (it goes through the vertical twice: a z-up camera would
  // flip there). An up vector starting as the plane's normal (y) stays exactly y.
  std::vector<Vec3> p, t;
  for (int k = 0; k <= 400; ++k) {
    const double s = 2 * pi * k / 400;
    p.push_back({std::cos(s), 0, std::sin(s)});
    t.push_back({-std::sin(s), 0, std::cos(s)});
  }
  const auto up = tunnel::parallel_transport_up(p, t, {0, 1, 0});
  for (const Vec3& u : up) {
    EXPECT_NEAR(u[1], 1.0, 1e-12);
  }
}

TEST(ParallelTransport, HelixTwistMatchesTheRotationMinimisingFrame) {
  // Helix (R cos s, R sin s, c s): a rotation-minimising frame turns about the tangent
  // relative to the Frenet frame at the rate of the torsion, τ = c / (R² + c²) per unit
  // arc length. After a total arc length L the up vector, measured in the Frenet frame,
  // has turned by −τ L from where it started.
  const double R = 1.0, c = 0.5, turns = 2;
  const int n = 4000;
  std::vector<Vec3> p, t, normal, binormal;
  const double speed = std::sqrt(R * R + c * c);
  for (int k = 0; k <= n; ++k) {
    const double s = 2 * pi * turns * k / n;
    p.push_back({R * std::cos(s), R * std::sin(s), c * s});
    t.push_back({-R * std::sin(s) / speed, R * std::cos(s) / speed, c / speed});
    normal.push_back({-std::cos(s), -std::sin(s), 0});
    binormal.push_back({c * std::sin(s) / speed, -c * std::cos(s) / speed, R / speed});
  }
  const auto up = tunnel::parallel_transport_up(p, t, normal[0]);
  const double length = 2 * pi * turns * speed;
  const double tau = c / (R * R + c * c);
  const double turned = std::atan2(dot(up.back(), binormal.back()), dot(up.back(), normal.back()));
  const double expected = std::remainder(-tau * length, 2 * pi);
  EXPECT_NEAR(std::remainder(turned - expected, 2 * pi), 0.0, 1e-4);
  for (std::size_t k = 0; k < up.size(); ++k) {
    EXPECT_NEAR(dot(up[k], t[k]), 0.0, 1e-12);
    EXPECT_NEAR(dot(up[k], up[k]), 1.0, 1e-12);
  }
}

TEST(Flythrough, PosesFollowTheSplineWithoutFlips) {
  // A tunnel that dips down, runs through the vertical and turns horizontal again.
  Tunnel tunnel;
  tunnel.knots = {{0, 0, 0.05},        {0.01, 0, 0.045},    {0.02, 0, 0.03},
                  {0.02, 0.005, 0.02}, {0.015, 0.01, 0.01}, {0.03, 0.01, 0.005}};
  const double step = 0.0005;
  const auto poses = tunnel::flythrough_path(tunnel, step, 0);
  const double length = tunnel::sample_by_arc_length(tunnel.knots, 2).back().arc_length;
  ASSERT_EQ(poses.size(), static_cast<std::size_t>(std::floor(length / step)) + 1);
  EXPECT_NEAR(poses.front().position[0], 0, 1e-12);
  EXPECT_NEAR(poses.front().position[2], 0.05, 1e-12);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto& pose = poses[k];
    EXPECT_NEAR(dot(pose.forward, pose.up), 0.0, 1e-9);
    EXPECT_NEAR(dot(pose.up, pose.up), 1.0, 1e-9);
    EXPECT_NEAR(pose.arc_length, std::min(length, k * step), 1e-12);
    if (k > 0) {
      // Consecutive up vectors turn a little, never flip.
      EXPECT_GT(dot(pose.up, poses[k - 1].up), 0.95) << "at " << k;
    }
  }
  // The first up is world z made ⟂ the tangent, so it points upwards.
  EXPECT_GT(poses.front().up[2], 0.5);
  // Looking ahead: the camera faces the point further along.
  const auto ahead = tunnel::flythrough_path(tunnel, step, 0.005);
  const auto target = tunnel::flythrough_path(tunnel, 0.005, 0)[1].position;
  const Vec3 d{target[0] - ahead[0].position[0], target[1] - ahead[0].position[1],
               target[2] - ahead[0].position[2]};
  EXPECT_NEAR(dot(ahead[0].forward, d) / std::sqrt(dot(d, d)), 1.0, 1e-6);
  EXPECT_THROW((void)tunnel::flythrough_path(tunnel, 0, 0), ParameterError);
  EXPECT_THROW((void)tunnel::flythrough_path(tunnel, std::nan(""), 0), ParameterError);
}

// Centroids filling a cone (apex up) of half-angle `alpha` about the vertical axis
// through (ax, ay), on a floor at z = 0, on a jittered lattice of spacing `h`.
std::vector<Vec3> grain_cone(double alpha, double base_radius, double h, double ax, double ay) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2 * h, 0.2 * h);
  const double height = base_radius / std::tan(alpha);
  std::vector<Vec3> points;
  for (double z = 0; z <= height; z += h) {
    const double r_max = (height - z) * std::tan(alpha);
    for (double x = -base_radius; x <= base_radius; x += h) {
      for (double y = -base_radius; y <= base_radius; y += h) {
        const Vec3 p{x + jitter(rng), y + jitter(rng), z + jitter(rng)};
        if (std::hypot(p[0], p[1]) <= (height - std::max(0.0, p[2])) * std::tan(alpha) &&
            r_max >= 0 && p[2] >= 0) {
          points.push_back({p[0] + ax, p[1] + ay, p[2]});
        }
      }
    }
  }
  return points;
}

TEST(AngleOfRepose, ConeOfHalfAngleAlphaGivesNinetyMinusAlpha) {
  for (const double alpha_deg : {50.0, 58.0, 65.0}) {
    const double alpha = alpha_deg * pi / 180;
    const auto cone = grain_cone(alpha, 0.03, 0.001, 0.004, -0.002);
    const auto m = analysis::measure_angle_of_repose(cone);
    EXPECT_EQ(m.flanks, 36u) << alpha_deg;
    EXPECT_NEAR(m.axis_xy[0], 0.004, 5e-4);
    EXPECT_NEAR(m.mean_angle_rad * 180 / pi, 90 - alpha_deg, 1.0) << alpha_deg;
    EXPECT_LT(m.std_angle_rad * 180 / pi, 1.0) << alpha_deg;
    for (const auto& s : m.sections) {
      // s < 0 flank rises towards the axis (positive slope), s > 0 falls.
      EXPECT_GT(s.slope[0], 0);
      EXPECT_LT(s.slope[1], 0);
    }
  }
}

TEST(AngleOfRepose, RefusesBadInput) {
  std::vector<Vec3> few(5, Vec3{0, 0, 0});
  EXPECT_THROW((void)analysis::measure_angle_of_repose(few), ParameterError);
  auto cone = grain_cone(1.0, 0.02, 0.001, 0, 0);
  analysis::ReposeOptions band;
  band.lower_fraction = 0.9;
  band.upper_fraction = 0.5;
  EXPECT_THROW((void)analysis::measure_angle_of_repose(cone, band), ParameterError);
  cone[3][2] = std::nan("");
  EXPECT_THROW((void)analysis::measure_angle_of_repose(cone), ParameterError);
}

}  // namespace
}  // namespace burrow

namespace burrow {
namespace {

TEST(Pile, ColumnCollapsesIntoARestingPileTheSameOnAnyThreadCount) {
  dem::PileOptions o;
  o.grains = 40;
  o.nodes = 80;
  // A short wide column: it collapses within 0.3 s of simulated time (100k steps).
  o.column_radius_diameters = 4;
  o.max_steps = 150000;
  o.check_interval_steps = 500;
  o.threads = 1;
  const dem::PileResult one = dem::run_pile(Parameters{}, o);
  o.threads = 2;
  const dem::PileResult two = dem::run_pile(Parameters{}, o);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.project.grains.centroid, two.project.grains.centroid);

  const GrainTable& g = one.project.grains;
  ASSERT_EQ(g.size(), 40u);
  ASSERT_EQ(one.project.avatars.size(), 40u);
  ASSERT_EQ(one.project.simulation_frames.size(), 1u);
  // The column stood four layers (≈ 7 d) tall with no centre farther than 3.2 d from the
  // axis; at rest the grains are lower and spread wider, every one on the plate or on
  // others (no centre below a fraction of its radius), and they stopped moving.
  double top = 0, reach = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_GT(g.centroid[i][2], 0.4 * g.equivalent_radius[i]) << i;
    top = std::max(top, g.centroid[i][2]);
    reach = std::max(reach, std::hypot(g.centroid[i][0], g.centroid[i][1]));
    // The avatars sit where the grains came to rest.
    EXPECT_EQ(one.project.avatars.center_of_mass[i], g.centroid[i]);
  }
  EXPECT_GT(reach, 3.3 * 2.3e-3);
  EXPECT_LT(top, 3 * 2.3e-3);
  EXPECT_TRUE(one.converged);
  EXPECT_LT(one.kinetic_energy, one.kinetic_energy_threshold);
  EXPECT_GT(one.measurement.flanks, 0u);

  o.grains = 5;
  EXPECT_THROW((void)dem::run_pile(Parameters{}, o), ParameterError);
}

}  // namespace
}  // namespace burrow

#include "burrow/avatar/slice_labels.h"
#include "burrow/synth/starter_sample.h"

namespace burrow {
namespace {

// The starter sample's avatars are exact spheres: a pixel centre is labelled with a grain
// exactly when it lies inside that sphere (up to the level set's grid error), on every
// axis, and through a registration transform.
TEST(SliceLabels, AvatarSpheresLabelThePixelsInsideThem) {
  const Project p = synth::make_starter_project({});
  const Volume& v = p.scans[0].volume;
  const double h = v.spacing[0];
  // A frame scan seen through a small rotation and shift.
  const double angle = 0.05;
  const RigidTransform turned{{std::cos(angle / 2), 0.3 * std::sin(angle / 2),
                               0.2 * std::sin(angle / 2), std::sqrt(0.87) * std::sin(angle / 2)},
                              {2 * h, -h, 0.5 * h}};
  for (const RigidTransform& to_reference : {RigidTransform{}, turned}) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto a = static_cast<std::size_t>(axis);
      const std::int64_t index = v.dims[a] / 2;
      const auto geometry = avatar::slice_geometry(v, axis, index);
      const auto labels = avatar::label_slice(p.avatars, p.grains, v, axis, index, to_reference);
      ASSERT_EQ(labels.size(), static_cast<std::size_t>(geometry.width * geometry.height));
      const std::size_t ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
      std::size_t labelled = 0, checked = 0;
      for (std::int64_t pv = 0; pv < geometry.height; ++pv) {
        for (std::int64_t pu = 0; pu < geometry.width; ++pu) {
          Vec3 x{};
          x[a] = v.origin[a] + static_cast<double>(index) * v.spacing[a];
          x[ua] = v.origin[ua] + static_cast<double>(pu) * v.spacing[ua];
          x[va] = v.origin[va] + static_cast<double>(pv) * v.spacing[va];
          const Vec3 w = transform_point(to_reference, x);
          // The sphere the pixel is deepest in, if any, by the exact distance.
          std::int64_t inside = -1;
          double depth = 0;
          bool ambiguous = false;
          for (std::size_t g = 0; g < p.avatars.size(); ++g) {
            const Vec3& c = p.avatars.center_of_mass[g];
            const double d =
                std::hypot(w[0] - c[0], w[1] - c[1], w[2] - c[2]) - p.avatars.bounding_radius[g];
            ambiguous = ambiguous || std::abs(d) < 0.5 * h;
            if (d < depth) {
              depth = d;
              inside = static_cast<std::int64_t>(g);
            }
          }
          const std::uint32_t label = labels[static_cast<std::size_t>(pu + geometry.width * pv)];
          labelled += label != 0 ? 1 : 0;
          if (ambiguous) {
            continue;  // within half a voxel of a surface: the grid's error decides
          }
          ++checked;
          ASSERT_EQ(label, static_cast<std::uint32_t>(inside + 1))
              << "axis " << axis << " pixel " << pu << "," << pv;
        }
      }
      EXPECT_GT(labelled, 100u) << axis;
      EXPECT_GT(checked, labels.size() / 2) << axis;
    }
  }
  // Absent grains are left out; a project without avatars uses the equivalent spheres.
  const std::int64_t mid = v.dims[2] / 2;
  const auto all = avatar::label_slice(p.avatars, p.grains, v, 2, mid);
  std::vector<std::uint8_t> present(p.grains.size(), 1);
  const std::uint32_t some = *std::max_element(all.begin(), all.end());
  present[some - 1] = 0;
  const auto without = avatar::label_slice(p.avatars, p.grains, v, 2, mid, {}, present);
  EXPECT_EQ(std::count(without.begin(), without.end(), some), 0);
  EXPECT_EQ(std::count(without.begin(), without.end(), 0u),
            std::count(all.begin(), all.end(), 0u) + std::count(all.begin(), all.end(), some));
  const auto spheres = avatar::label_slice(AvatarSet{}, p.grains, v, 2, mid);
  std::size_t agree = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    agree += spheres[k] == all[k] ? 1 : 0;
  }
  EXPECT_GT(agree, all.size() * 95 / 100);
  EXPECT_THROW((void)avatar::label_slice(p.avatars, p.grains, v, 3, 0), ParameterError);
  EXPECT_THROW((void)avatar::label_slice(p.avatars, p.grains, v, 2, v.dims[2]), ParameterError);
}

}  // namespace
}  // namespace burrow

#include "burrow/analysis/exposed_grains.h"

namespace burrow {
namespace {

// A simple-cubic block of 16³ touching grains: the outer layers are exposed, the core is
// not; digging a vertical shaft from the top exposes its walls down to the bottom.
TEST(ExposedGrains, TheShellAndTunnelWallsOfABlockAreExposedItsCoreIsNot) {
  const int n = 16;
  const double d = 1e-3;
  std::vector<Vec3> centres;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        centres.push_back({i * d, j * d, k * d});
  const auto at = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i + n * (j + n * k));
  };
  std::vector<std::uint8_t> solid(centres.size(), 1);
  const auto exposed = analysis::exposed_grains(centres, solid, d);
  std::size_t count = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const bool outer = i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1;
        if (outer) {
          ASSERT_EQ(exposed[at(i, j, k)], 1) << i << " " << j << " " << k;
        }
        const bool deep = std::min({i, j, k, n - 1 - i, n - 1 - j, n - 1 - k}) >= 5;
        if (deep) {
          ASSERT_EQ(exposed[at(i, j, k)], 0) << i << " " << j << " " << k;
        }
        count += exposed[at(i, j, k)];
      }
  EXPECT_LT(count, centres.size() * 3 / 4);
  // A shaft 2×2 grains wide from the top to the bottom.
  for (int k = 0; k < n; ++k)
    for (int j = 7; j <= 8; ++j)
      for (int i = 7; i <= 8; ++i)
        solid[at(i, j, k)] = 0;
  const auto dug = analysis::exposed_grains(centres, solid, d);
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(dug[at(6, 7, k)], 1) << k;  // the shaft's wall, all the way down
    EXPECT_EQ(dug[at(9, 8, k)], 1) << k;
    EXPECT_EQ(dug[at(7, 7, k)], 0) << k;  // dug out: not drawn at all
  }
  // Without the tunnel rule the shaft still opens to the top: its wall is outside-reachable.
  const auto open_only = analysis::exposed_grains(centres, solid, d, false);
  EXPECT_EQ(open_only[at(6, 7, n / 2)], 1);
}

}  // namespace
}  // namespace burrow
