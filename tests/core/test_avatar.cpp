// Avatars of analytic shapes against their exact level set, volume, centre of mass and
// inertia (docs/algorithms.md "Avatars" states the bounds).

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <numbers>

#include "burrow/avatar/build_avatars.h"
#include "burrow/avatar/level_set.h"
#include "burrow/error.h"
#include "burrow/segment/label_statistics.h"

namespace burrow {
namespace {

constexpr double voxel = 1e-4;  // 0.1 mm
constexpr double density = 2650;
constexpr double pi = std::numbers::pi;

using Shape = std::function<double(const Eigen::Vector3d&)>;  // < 0 inside (any scale)

// A label volume of one grain: voxels whose centre lies inside `inside`.
Volume voxelise(Index3 dims, const Shape& inside, std::uint32_t label = 5) {
  Volume v = Volume::allocate(dims, {voxel, voxel, voxel}, VoxelType::uint32);
  auto out = v.as<std::uint32_t>();
  std::size_t at = 0;
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++at)
        if (inside(voxel * Eigen::Vector3d(double(i), double(j), double(k))) < 0)
          out[at] = label;
  return v;
}

avatar::AvatarBuild build(const Volume& labels, Parameters p = {}) {
  const GrainTable grains = segment::measure_labels(labels, density);
  return avatar::build_avatars(labels, grains, p);
}

Eigen::Vector3d world_of_node(const AvatarView& a, const std::array<float, 3>& n) {
  const Eigen::Quaterniond q(a.orientation[0], a.orientation[1], a.orientation[2],
                             a.orientation[3]);
  return q * Eigen::Vector3d(n[0], n[1], n[2]) +
         Eigen::Vector3d(a.center_of_mass[0], a.center_of_mass[1], a.center_of_mass[2]);
}

TEST(LevelSet, ReinitialisationOfASphereIsADistance) {
  // φ0 = |x|² − r² has the right zero set but is no distance; afterwards |x| − r.
  avatar::LevelSetGrid g;
  g.dims = {33, 33, 33};
  g.spacing = 1.0;
  g.origin = {-16, -16, -16};
  const double r = 9.3;
  g.phi.resize(33 * 33 * 33);
  for (std::int64_t k = 0; k < 33; ++k)
    for (std::int64_t j = 0; j < 33; ++j)
      for (std::int64_t i = 0; i < 33; ++i) {
        const double x = double(i) - 16, y = double(j) - 16, z = double(k) - 16;
        g.phi[g.index(i, j, k)] = static_cast<float>(x * x + y * y + z * z - r * r);
      }
  std::vector<float> scratch;
  avatar::reinitialise(g, scratch);
  double worst_near = 0, worst = 0;
  for (std::int64_t k = 0; k < 33; ++k)
    for (std::int64_t j = 0; j < 33; ++j)
      for (std::int64_t i = 0; i < 33; ++i) {
        const double x = double(i) - 16, y = double(j) - 16, z = double(k) - 16;
        const double exact = std::sqrt(x * x + y * y + z * z) - r;
        const double error = std::abs(g.phi[g.index(i, j, k)] - exact);
        worst = std::max(worst, error);
        if (std::abs(exact) < 3)
          worst_near = std::max(worst_near, error);
      }
  // Within three cells of the surface the error is that of the trilinear interpolant of
  // φ0 (≈ h²/8 · |φ0''| / |∇φ0| ≈ 0.03 cells here); farther out, where closest points are
  // only propagated, up to half a cell.
  EXPECT_LT(worst_near, 0.06);  // cells
  EXPECT_LT(worst, 0.5);
}

TEST(LevelSet, PlaneIsReproducedExactly) {
  avatar::LevelSetGrid g;
  g.dims = {12, 10, 8};
  g.spacing = 0.5;
  g.origin = {0, 0, 0};
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2).normalized();
  g.phi.resize(12 * 10 * 8);
  auto plane = [&](double x, double y, double z) { return n.dot(Eigen::Vector3d(x, y, z)) - 3.1; };
  for (std::int64_t k = 0; k < 8; ++k)
    for (std::int64_t j = 0; j < 10; ++j)
      for (std::int64_t i = 0; i < 12; ++i)
        g.phi[g.index(i, j, k)] = static_cast<float>(
            7 * plane(0.5 * double(i), 0.5 * double(j), 0.5 * double(k)));  // scaled: no distance
  std::vector<float> scratch;
  avatar::reinitialise(g, scratch);
  // Exact within three cells of the surface (refined closest points), within a tenth of a
  // cell beyond.
  for (std::int64_t k = 0; k < 8; ++k)
    for (std::int64_t j = 0; j < 10; ++j)
      for (std::int64_t i = 0; i < 12; ++i) {
        const double exact = plane(0.5 * double(i), 0.5 * double(j), 0.5 * double(k));
        // Only where the closest point of the plane lies inside the grid: the level set
        // knows no surface outside it.
        const Eigen::Vector3d foot =
            Eigen::Vector3d(0.5 * double(i), 0.5 * double(j), 0.5 * double(k)) - exact * n;
        if ((foot.array() < 0).any() || foot[0] > 5.5 || foot[1] > 4.5 || foot[2] > 3.5)
          continue;
        EXPECT_NEAR(g.phi[g.index(i, j, k)], exact, std::abs(exact) < 1.5 ? 1e-4 : 0.05);
      }
}

TEST(LevelSet, SamplingInterpolatesLinearFunctionsExactly) {
  avatar::LevelSetGrid g;
  g.dims = {4, 5, 6};
  g.spacing = 0.25;
  g.origin = {1, 2, 3};
  g.phi.resize(4 * 5 * 6);
  for (std::int64_t k = 0; k < 6; ++k)
    for (std::int64_t j = 0; j < 5; ++j)
      for (std::int64_t i = 0; i < 4; ++i)
        g.phi[g.index(i, j, k)] = static_cast<float>(0.5 * i - 0.25 * j + 0.75 * k);
  const auto s = avatar::sample(g.ref(), {1.3, 2.6, 3.9});
  ASSERT_TRUE(s.inside);
  EXPECT_NEAR(s.phi, 0.5 * 1.2 - 0.25 * 2.4 + 0.75 * 3.6, 1e-6);
  EXPECT_NEAR(s.gradient[0], 2.0, 1e-6);
  EXPECT_NEAR(s.gradient[1], -1.0, 1e-6);
  EXPECT_NEAR(s.gradient[2], 3.0, 1e-6);
  EXPECT_FALSE(avatar::sample(g.ref(), {0.9, 2.5, 3.5}).inside);
  EXPECT_FALSE(avatar::sample(g.ref(), {1.5, 2.5, std::nan("")}).inside);
}

TEST(LevelSet, MassPropertiesOfAnExactSphere) {
  // Smoothed-Heaviside integration of an exact distance: second-order accurate.
  const double r = 10;
  avatar::LevelSetGrid g;
  g.dims = {29, 29, 29};
  g.spacing = 1;
  g.origin = {-13.7, -14, -14.2};  // off-centre: the centre of mass must come out at 0
  g.phi.resize(29 * 29 * 29);
  for (std::int64_t k = 0; k < 29; ++k)
    for (std::int64_t j = 0; j < 29; ++j)
      for (std::int64_t i = 0; i < 29; ++i) {
        const Eigen::Vector3d x(g.origin[0] + double(i), g.origin[1] + double(j),
                                g.origin[2] + double(k));
        g.phi[g.index(i, j, k)] = static_cast<float>(x.norm() - r);
      }
  const auto mp = avatar::integrate_mass_properties(g.ref(), 1.0, 1.0);
  const double volume = 4.0 / 3.0 * pi * r * r * r;
  EXPECT_NEAR(mp.volume / volume, 1, 0.005);
  EXPECT_NEAR(mp.surface_area / (4 * pi * r * r), 1, 0.01);
  // The smoothed Heaviside spreads the surface over ±ε with variance v = (1/3 − 2/π²) ε²,
  // which biases I/(m r²) by about 7 v / r² = 0.9 % here; volume and area only to second
  // order in the grid.
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(mp.center_of_mass[d], 0, 0.01);
    EXPECT_NEAR(mp.inertia[d] / (0.4 * mp.mass * r * r),
                1 + 7 * (1.0 / 3 - 2 / (pi * pi)) / (r * r), 0.005);
    EXPECT_NEAR(mp.inertia[3 + d] / mp.inertia[0], 0, 1e-3);
  }
}

struct Expected {
  double volume;
  Eigen::Vector3d centre;
  Eigen::Vector3d moments;  ///< ascending, per unit mass (m²)
  double bounding_radius;
};

// Checks one built avatar against the exact shape; tolerances are fractions (volume,
// moments) or voxels (positions), chosen from the voxelisation error of the labels.
void expect_matches(const avatar::AvatarBuild& b, const Shape& exact_distance, const Expected& e,
                    double volume_tolerance, double moment_tolerance, std::int64_t nodes) {
  ASSERT_EQ(b.avatars.size(), 1u);
  ASSERT_TRUE(b.failed.empty());
  const AvatarView a = b.avatars.view(0);
  EXPECT_NEAR(a.mass / density / e.volume, 1, volume_tolerance);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(a.center_of_mass[d], e.centre[d], 0.1 * voxel) << "axis " << d;
  Eigen::Vector3d moments(a.principal_inertia[0], a.principal_inertia[1], a.principal_inertia[2]);
  std::sort(moments.data(), moments.data() + 3);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(moments[d] / a.mass / e.moments[d], 1, moment_tolerance) << "moment " << d;
  EXPECT_NEAR(a.bounding_radius, e.bounding_radius, 0.6 * voxel);
  ASSERT_EQ(static_cast<std::int64_t>(a.nodes.size()), nodes);
  // Nodes lie on the exact surface, and are spread evenly: no two much closer than the
  // spacing an even spread gives.
  double worst = 0, closest = 1e9, area_per_node = 0;
  for (const auto& n : a.nodes)
    worst = std::max(worst, std::abs(exact_distance(world_of_node(a, n))));
  EXPECT_LT(worst, 0.5 * voxel);
  for (std::size_t p = 0; p < a.nodes.size(); ++p)
    for (std::size_t q = p + 1; q < a.nodes.size(); ++q)
      closest =
          std::min(closest, (world_of_node(a, a.nodes[p]) - world_of_node(a, a.nodes[q])).norm());
  area_per_node = b.surface_area[0] / double(nodes);
  EXPECT_GT(closest, 0.5 * std::sqrt(area_per_node));
  // The level set is a signed distance to the exact surface near it.
  const Eigen::Quaterniond q(a.orientation[0], a.orientation[1], a.orientation[2],
                             a.orientation[3]);
  const Eigen::Vector3d com(a.center_of_mass[0], a.center_of_mass[1], a.center_of_mass[2]);
  double worst_phi = 0;
  for (std::int64_t k = 0; k < a.grid_dims[2]; ++k)
    for (std::int64_t j = 0; j < a.grid_dims[1]; ++j)
      for (std::int64_t i = 0; i < a.grid_dims[0]; ++i) {
        const double phi =
            a.phi[static_cast<std::size_t>(i + a.grid_dims[0] * (j + a.grid_dims[1] * k))];
        if (std::abs(phi) > 2 * voxel)
          continue;
        const Eigen::Vector3d body(a.grid_origin[0] + a.grid_spacing * double(i),
                                   a.grid_origin[1] + a.grid_spacing * double(j),
                                   a.grid_origin[2] + a.grid_spacing * double(k));
        worst_phi = std::max(worst_phi, std::abs(phi - exact_distance(q * body + com)));
      }
  EXPECT_LT(worst_phi, 0.6 * voxel);
}

TEST(Avatar, SphereMatchesTheExactSolid) {
  const Eigen::Vector3d c(20.3 * voxel, 19.6 * voxel, 21.1 * voxel);
  const double r = 12 * voxel;
  Shape distance = [&](const Eigen::Vector3d& x) { return (x - c).norm() - r; };
  const avatar::AvatarBuild b = build(voxelise({42, 42, 44}, distance));
  expect_matches(b, distance,
                 {4.0 / 3.0 * pi * r * r * r, c, Eigen::Vector3d::Constant(0.4 * r * r), r}, 0.02,
                 0.03, 500);
  EXPECT_NEAR(b.surface_area[0] / (4 * pi * r * r), 1, 0.03);
}

TEST(Avatar, RotatedEllipsoidMatchesTheExactSolid) {
  const Eigen::Vector3d c(25.2 * voxel, 24.7 * voxel, 23.9 * voxel);
  const double a = 15 * voxel, bb = 10 * voxel, cc = 7 * voxel;
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()))
                                       .toRotationMatrix();
  // Exact distance to the ellipsoid: its closest point is q_i = a_i² p_i / (a_i² + t) for the
  // one root t > −min a_i² of Σ a_i² p_i² / (a_i² + t)² = 1, found by bisection.
  Shape distance = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d p = rotation.transpose() * (x - c);
    const Eigen::Vector3d a2(a * a, bb * bb, cc * cc);
    auto excess = [&](double t) {
      double sum = 0;
      for (int d = 0; d < 3; ++d)
        sum += a2[d] * p[d] * p[d] / ((a2[d] + t) * (a2[d] + t));
      return sum - 1;
    };
    double lo = -a2.minCoeff() * (1 - 1e-12), hi = 1e-6;
    while (excess(hi) > 0)
      hi *= 2;
    for (int iteration = 0; iteration < 200; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      (excess(mid) > 0 ? lo : hi) = mid;
    }
    const double t = 0.5 * (lo + hi);
    const Eigen::Vector3d q(a2[0] * p[0] / (a2[0] + t), a2[1] * p[1] / (a2[1] + t),
                            a2[2] * p[2] / (a2[2] + t));
    return t >= 0 ? (p - q).norm() : -(p - q).norm();
  };
  Shape inside = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d p = rotation.transpose() * (x - c);
    return p[0] * p[0] / (a * a) + p[1] * p[1] / (bb * bb) + p[2] * p[2] / (cc * cc) - 1;
  };
  const avatar::AvatarBuild b = build(voxelise({52, 52, 50}, inside));
  const Eigen::Vector3d moments((bb * bb + cc * cc) / 5, (a * a + cc * cc) / 5,
                                (a * a + bb * bb) / 5);
  expect_matches(b, distance, {4.0 / 3.0 * pi * a * bb * cc, c, moments, a}, 0.02, 0.03, 500);
}

TEST(Avatar, BoxMatchesTheExactSolidUpToRoundedEdges) {
  // A 20 × 14 × 10 voxel box aligned with the grid: smoothing rounds its edges, which
  // costs 0.88 σ² of area per unit edge length (the ½ iso-line of a blurred quarter
  // plane), 1.4 % of the volume at σ = 0.5 voxel.
  const Eigen::Vector3d lo(6, 7, 8), hi(25, 20, 17);  // voxel indices, inclusive
  const Eigen::Vector3d c = voxel * (lo + hi) / 2;
  const Eigen::Vector3d half = voxel * ((hi - lo) / 2 + Eigen::Vector3d::Constant(0.5));
  Shape distance = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d q = (x - c).cwiseAbs() - half;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
  const avatar::AvatarBuild b = build(voxelise({32, 28, 26}, distance));
  const Eigen::Vector3d e = 2 * half;  // edge lengths
  const Eigen::Vector3d moments((e[1] * e[1] + e[2] * e[2]) / 12, (e[0] * e[0] + e[2] * e[2]) / 12,
                                (e[0] * e[0] + e[1] * e[1]) / 12);
  Eigen::Vector3d sorted = moments;
  std::sort(sorted.data(), sorted.data() + 3);
  // Nodes sit on the rounded edges, inside the sharp box: allow the rounding there.
  const AvatarView a = b.avatars.view(0);
  EXPECT_NEAR(a.mass / density / e.prod(), 1, 0.02);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(a.center_of_mass[d], c[d], 0.1 * voxel);
  Eigen::Vector3d got(a.principal_inertia[0], a.principal_inertia[1], a.principal_inertia[2]);
  std::sort(got.data(), got.data() + 3);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(got[d] / a.mass / sorted[d], 1, 0.03);
  for (const auto& n : a.nodes)
    EXPECT_LT(std::abs(distance(world_of_node(a, n))), 1.0 * voxel);
  EXPECT_LT(a.bounding_radius, half.norm() + 0.1 * voxel);
  EXPECT_GT(a.bounding_radius, half.norm() - 1.0 * voxel);
}

TEST(Avatar, NodeCountIsAParameterAndGridHasTenCellsPerRadius) {
  const Eigen::Vector3d c(15 * voxel, 15 * voxel, 15 * voxel);
  const double r = 9 * voxel;
  Shape distance = [&](const Eigen::Vector3d& x) { return (x - c).norm() - r; };
  Parameters p;
  p.avatar.surface_nodes = 120;
  p.avatar.min_cells_per_radius = 12;
  const avatar::AvatarBuild b = build(voxelise({31, 31, 31}, distance), p);
  ASSERT_EQ(b.avatars.size(), 1u);
  EXPECT_EQ(b.avatars.view(0).nodes.size(), 120u);
  const GrainTable grains = segment::measure_labels(voxelise({31, 31, 31}, distance), density);
  EXPECT_NEAR(b.avatars.grid_spacing[0], grains.equivalent_radius[0] / 12, 1e-12);
}

TEST(Avatar, ResultDoesNotDependOnTheThreadCountOrOrder) {
  // Two grains built together equal each built alone.
  Shape two = [&](const Eigen::Vector3d& x) {
    return std::min((x - voxel * Eigen::Vector3d(10, 10, 10)).norm() - 6 * voxel,
                    (x - voxel * Eigen::Vector3d(26, 11, 10)).norm() - 7 * voxel);
  };
  Volume labels = voxelise({38, 22, 22}, two);
  for (std::size_t at = 0; at < labels.as<std::uint32_t>().size(); ++at) {
    const std::int64_t i = static_cast<std::int64_t>(at) % 38;
    if (labels.as<std::uint32_t>()[at] != 0 && i >= 18)
      labels.as<std::uint32_t>()[at] = 9;
  }
  const avatar::AvatarBuild both = build(labels);
  ASSERT_EQ(both.avatars.size(), 2u);
  Volume only9 = labels;
  for (auto& v : only9.as<std::uint32_t>())
    v = v == 9 ? 9 : 0;
  const avatar::AvatarBuild alone = build(only9);
  ASSERT_EQ(alone.avatars.size(), 1u);
  const AvatarView x = both.avatars.view(1), y = alone.avatars.view(0);
  EXPECT_EQ(x.grain_id, 9u);
  EXPECT_EQ(x.mass, y.mass);
  EXPECT_TRUE(std::equal(x.phi.begin(), x.phi.end(), y.phi.begin(), y.phi.end()));
  EXPECT_TRUE(std::equal(x.nodes.begin(), x.nodes.end(), y.nodes.begin(), y.nodes.end()));
  // And on one thread, the same bits as on all.
  avatar::AvatarBuild serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = build(labels);
  }
  EXPECT_EQ(serial.avatars, both.avatars);
  EXPECT_EQ(serial.surface_area, both.surface_area);
}

TEST(Avatar, RefusesLabelsThatAreNotUint32) {
  Volume grey = Volume::allocate({4, 4, 4}, {voxel, voxel, voxel}, VoxelType::uint8);
  EXPECT_THROW((void)avatar::build_avatars(grey, GrainTable{}, Parameters{}), FileError);
}

}  // namespace
}  // namespace burrow

namespace burrow {
namespace {

// Found by fuzz_project_values: a project's grid dims of 2^62 × 4 × 1 multiplied to 2^64,
// which wraps to 0 (signed overflow, undefined) and matched an avatar of no cells.
TEST(AvatarSet, HugeGridDimsAreInconsistentNotAnOverflow) {
  AvatarSet set;
  const std::vector<float> phi(8, -1e-4f);
  const std::vector<std::array<float, 3>> nodes(4, {0, 0, 0});
  set.append(1, {2, 2, 2}, 1e-4, {0, 0, 0}, phi, nodes, 1e-6, {0, 0, 0}, {1, 1, 1},
             Quat{1, 0, 0, 0});
  ASSERT_TRUE(set.consistent());
  set.grid_dims[0] = {std::int64_t{1} << 62, 4, 1};
  set.phi.clear();
  set.phi_offset = {0, 0};
  EXPECT_FALSE(set.consistent());
}

}  // namespace
}  // namespace burrow
