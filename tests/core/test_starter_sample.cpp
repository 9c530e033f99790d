#include <gtest/gtest.h>

#include <cmath>

#include "burrow/synth/starter_sample.h"

namespace burrow {
namespace {

TEST(StarterSample, GrainsRestWithoutOverlapInsideTheContainer) {
  const Project p = synth::make_starter_project({});
  ASSERT_GT(p.grains.size(), 50u);
  ASSERT_EQ(p.avatars.size(), p.grains.size());
  ASSERT_TRUE(p.grains.consistent());
  ASSERT_TRUE(p.avatars.consistent());
  const Container& c = p.container;
  for (std::size_t a = 0; a < p.avatars.size(); ++a) {
    const Vec3& x = p.avatars.center_of_mass[a];
    const double r = p.avatars.bounding_radius[a];
    EXPECT_GE(x[2] - r, c.axis_center[2] - 1e-9);
    EXPECT_LE(x[2] + r, c.axis_center[2] + c.height + 1e-9);
    for (std::size_t b = a + 1; b < p.avatars.size(); ++b) {
      const Vec3& y = p.avatars.center_of_mass[b];
      const double d = std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]);
      // float nodes: bounding radii are exact to ~1e-7 relative
      EXPECT_GE(d, (r + p.avatars.bounding_radius[b]) * (1 - 1e-6)) << a << " " << b;
    }
  }
}

TEST(StarterSample, MeasuredGrainsAgreeWithTheSpheres) {
  const Project p = synth::make_starter_project({});
  for (std::size_t a = 0; a < p.grains.size(); ++a) {
    const double r = p.avatars.bounding_radius[a];
    const double h = p.scans[0].volume.spacing[0];
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(p.grains.centroid[a][d], p.avatars.center_of_mass[a][d], 0.25 * h);
    }
    EXPECT_NEAR(p.grains.equivalent_radius[a], r, 0.05 * r);
  }
}

TEST(StarterSample, AvatarLevelSetIsZeroAtTheNodesAndNegativeInside) {
  const Project p = synth::make_starter_project({});
  const AvatarView v = p.avatars.view(0);
  ASSERT_EQ(v.nodes.size(), static_cast<std::size_t>(p.parameters.avatar.surface_nodes));
  const auto n = v.grid_dims[0];
  const auto centre = static_cast<std::size_t>(((n / 2) * n + n / 2) * n + n / 2);
  EXPECT_NEAR(v.phi[centre], -v.bounding_radius, 1e-7);
  for (const auto& node : v.nodes) {
    EXPECT_NEAR(std::sqrt(node[0] * node[0] + node[1] * node[1] + node[2] * node[2]),
                v.bounding_radius, 1e-7);
  }
  EXPECT_LE(v.grid_spacing, v.bounding_radius / p.parameters.avatar.min_cells_per_radius + 1e-12);
}

TEST(StarterSample, ScanGreyLevelsSitEitherSideOf128) {
  const Project p = synth::make_starter_project({});
  std::array<std::int64_t, 256> histogram{};
  for (auto g : p.scans[0].volume.as<std::uint8_t>())
    ++histogram[g];
  EXPECT_GT(histogram[64], 0);
  EXPECT_GT(histogram[191], 0);
  std::int64_t below = 0, above = 0;
  for (int g = 0; g < 256; ++g)
    (g < 128 ? below : above) += histogram[g];
  EXPECT_GT(below, 0);
  EXPECT_GT(above, 0);
  EXPECT_EQ(histogram[0], 0);
}

TEST(StarterSample, DeterministicForASeedAndDifferentAcrossSeeds) {
  synth::StarterOptions o;
  o.grains = 30;
  const Project a = synth::make_starter_project(o);
  const Project b = synth::make_starter_project(o);
  EXPECT_EQ(a.grains, b.grains);
  EXPECT_EQ(a.scans, b.scans);
  o.seed = 2;
  const Project c = synth::make_starter_project(o);
  EXPECT_NE(a.grains.centroid, c.grains.centroid);
}

}  // namespace
}  // namespace burrow
