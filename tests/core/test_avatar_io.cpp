// Avatar surfaces and exports: meshes are closed and enclose the avatar's volume; the
// LS-DEM morphology format round-trips; .vdb files hold the level sets in the world.

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

#include "burrow/avatar/build_avatars.h"
#include "burrow/avatar/contraction.h"
#include "burrow/avatar/surface_mesh.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/lsdem_morphology.h"
#include "burrow/io/mesh_io.h"
#include "burrow/io/vdb_export.h"
#include "burrow/segment/label_contacts.h"
#include "burrow/segment/label_statistics.h"
#include "scratch_dir.h"

namespace burrow {
namespace {

constexpr double voxel = 1e-4;
constexpr double density = 2650;

// Two spheres of radius 8 and 7 voxels whose centres are 14.4 voxels apart, split by the
// plane between them, labelled 3 and 8.
Volume two_spheres() {
  Volume v = Volume::allocate({44, 26, 26}, {voxel, voxel, voxel}, VoxelType::uint32);
  auto out = v.as<std::uint32_t>();
  std::size_t at = 0;
  for (std::int64_t k = 0; k < 26; ++k)
    for (std::int64_t j = 0; j < 26; ++j)
      for (std::int64_t i = 0; i < 44; ++i, ++at) {
        const Eigen::Vector3d x{double(i), double(j), double(k)};
        const bool a = (x - Eigen::Vector3d(13, 12.5, 12.7)).norm() < 8;
        const bool b = (x - Eigen::Vector3d(27.4, 12.5, 12.7)).norm() < 7;
        if (a && (!b || i < 20))
          out[at] = 3;
        else if (b)
          out[at] = 8;
      }
  return v;
}

struct Built {
  Volume labels;
  GrainTable grains;
  ContactList contacts;
  avatar::AvatarBuild build;
};

const Built& built() {
  static const Built b = [] {
    Built x;
    x.labels = two_spheres();
    x.grains = segment::measure_labels(x.labels, density);
    x.contacts = segment::find_label_contacts(x.labels);
    x.build = avatar::build_avatars(x.labels, x.grains, Parameters{});
    return x;
  }();
  return b;
}

const ::testing::Environment* const remove_scratch =
    ::testing::AddGlobalTestEnvironment(new testing::RemoveScratchDir("burrow-avatar-io-"));

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = testing::process_scratch_dir("burrow-avatar-io-") / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(LabelContacts, TouchingSpheresShareTheirSplittingDisc) {
  const Built& b = built();
  ASSERT_EQ(b.contacts.size(), 1u);
  EXPECT_EQ(b.contacts.pairs[0], (std::array<std::uint32_t, 2>{3, 8}));
  // The balls overlap by 0.6 voxel; their lens has a circle of radius² = 8² − 7.72² = 4.4
  // voxels², area 13.8. Voxel faces between the two labels cover that circle and, being a
  // staircase, up to a few times more.
  const double faces = b.contacts.area[0] / (voxel * voxel);
  EXPECT_GT(faces, 13.8);
  EXPECT_LT(faces, 4 * 13.8);
  GrainTable g = b.grains;
  segment::count_coordination(g, b.contacts);
  EXPECT_EQ(g.coordination, (std::vector<std::uint32_t>{1, 1}));
}

TEST(SurfaceMesh, IsClosedAndEnclosesTheAvatarVolume) {
  const Built& b = built();
  ASSERT_EQ(b.build.avatars.size(), 2u);
  avatar::TriangleMesh mesh;
  avatar::extract_surface(avatar::LevelSetRef::of(b.build.avatars.view(0)), 3, mesh);
  // Every edge is shared by exactly two triangles, in opposite directions.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e)
      ++directed[{t[e], t[(e + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u);
  }
  const double volume = b.build.avatars.mass[0] / density;
  EXPECT_NEAR(avatar::enclosed_volume(mesh) / volume, 1, 0.03);  // outward normals: positive
  EXPECT_NEAR(avatar::surface_area(mesh) / b.build.surface_area[0], 1, 0.05);
  // Every other sample: about a quarter of the triangles, nearly the same volume.
  avatar::TriangleMesh coarse;
  avatar::extract_surface(avatar::LevelSetRef::of(b.build.avatars.view(0)), 3, coarse, 2);
  EXPECT_LT(coarse.triangles.size(), mesh.triangles.size() / 3);
  EXPECT_NEAR(avatar::enclosed_volume(coarse) / volume, 1, 0.06);
}

TEST(SurfaceMesh, StlAndVtpFilesHaveTheMeshesSize) {
  const Built& b = built();
  const avatar::TriangleMesh mesh = avatar::avatar_surfaces(b.build.avatars);
  const auto dir = scratch_dir("mesh");
  io::write_stl(mesh, dir / "a.stl");
  EXPECT_EQ(std::filesystem::file_size(dir / "a.stl"), 84 + 50 * mesh.triangles.size());
  io::write_vtp(mesh, dir / "a.vtp");
  const std::string vtp = io::read_text_file(dir / "a.vtp");
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(mesh.triangles.size()) + "\""),
            std::string::npos);
  // World placement: mesh vertices lie on the spheres.
  double worst = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& p = mesh.vertices[mesh.triangles[t][0]];
    const Eigen::Vector3d x = Eigen::Vector3d(p[0], p[1], p[2]) / voxel;
    const double d = mesh.triangle_grain[t] == 3
                         ? (x - Eigen::Vector3d(13, 12.5, 12.7)).norm() - 8
                         : (x - Eigen::Vector3d(27.4, 12.5, 12.7)).norm() - 7;
    if (x[0] < 18 || x[0] > 21)  // away from the cut
      worst = std::max(worst, std::abs(d));
  }
  EXPECT_LT(worst, 0.6);
}

TEST(LsdemMorphology, RoundTripsAvatarsAtTheirOwnSpacing) {
  const Built& b = built();
  // Export at each avatar's own grid spacing: no resampling, so the import must give the
  // same numbers to the 9 significant digits written.
  AvatarSet one;
  const AvatarView v = b.build.avatars.view(1);
  one.append(v.grain_id, v.grid_dims, v.grid_spacing, v.grid_origin, v.phi, v.nodes, v.mass,
             v.center_of_mass, v.principal_inertia, v.orientation);
  const auto dir = scratch_dir("lsdem");
  io::write_lsdem_morphologies(one, dir, v.grid_spacing);
  ASSERT_TRUE(std::filesystem::exists(dir / "morph_1.dat"));
  const AvatarSet back = io::read_lsdem_morphologies(dir, v.grid_spacing);
  ASSERT_EQ(back.size(), 1u);
  const AvatarView w = back.view(0);
  EXPECT_EQ(w.grain_id, 8u);
  EXPECT_EQ(w.grid_dims, v.grid_dims);
  EXPECT_NEAR(w.mass, v.mass, 1e-8 * v.mass);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(w.center_of_mass[d], v.center_of_mass[d], 1e-9);
    EXPECT_NEAR(w.grid_origin[d], v.grid_origin[d], 1e-11);
    EXPECT_NEAR(w.principal_inertia[d], v.principal_inertia[d], 1e-8 * v.principal_inertia[d]);
  }
  ASSERT_EQ(w.phi.size(), v.phi.size());
  for (std::size_t i = 0; i < v.phi.size(); ++i)
    ASSERT_NEAR(w.phi[i], v.phi[i], 1e-6 * voxel);
  ASSERT_EQ(w.nodes.size(), v.nodes.size());
  EXPECT_NEAR(w.bounding_radius, v.bounding_radius, 1e-6 * voxel);
}

TEST(LsdemMorphology, ResamplesOntoVoxelsAndKeepsTheSurface) {
  const Built& b = built();
  const auto dir = scratch_dir("lsdem-voxels");
  io::write_lsdem_morphologies(b.build.avatars, dir, voxel);
  const AvatarSet back = io::read_lsdem_morphologies(dir, voxel);
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t a = 0; a < 2; ++a) {
    EXPECT_EQ(back.grid_spacing[a], voxel);
    // Nodes of the original lie on the resampled surface, up to the error of
    // interpolating twice (largest at the rim of the cut, where curvature is highest).
    const AvatarView v = back.view(a);
    double worst = 0, sum = 0;
    for (const auto& n : b.build.avatars.view(a).nodes) {
      const auto s = avatar::sample(avatar::LevelSetRef::of(v), {n[0], n[1], n[2]});
      ASSERT_TRUE(s.inside);
      worst = std::max(worst, std::abs(s.phi));
      sum += std::abs(s.phi);
    }
    EXPECT_LT(worst, 0.25 * voxel);
    EXPECT_LT(sum / double(v.nodes.size()), 0.06 * voxel);
  }
}

TEST(LsdemMorphology, MalformedFilesAreRefusedNamingFileAndLine) {
  const auto dir = scratch_dir("lsdem-bad");
  EXPECT_THROW((void)io::read_lsdem_morphologies(dir, voxel), FileError);  // no morph_1.dat
  io::write_file_atomically(dir / "morph_1.dat",
                            "1e-6\n1 1 1\n1 1 1\n2\n0 0 0 1 1\n1\n2 2 2\n0 0 0 0 0 0 0 0\n");
  try {
    (void)io::read_lsdem_morphologies(dir, voxel);
    FAIL() << "five numbers for two nodes were accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("morph_1.dat' line 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 6"), std::string::npos) << e.what();
  }
  io::write_file_atomically(dir / "morph_1.dat",
                            "1e-6\n1 nan 1\n1 1 1\n1\n0 0 0\n1\n2 2 2\n0 0 0 0 0 0 0 0\n");
  EXPECT_THROW((void)io::read_lsdem_morphologies(dir, voxel), FileError);
  EXPECT_THROW((void)io::read_lsdem_morphologies(dir, 0.0), ParameterError);
}

TEST(Vdb, GridsHoldTheLevelSetsInTheWorld) {
  const Built& b = built();
  const auto dir = scratch_dir("vdb");
  io::write_vdb(b.build.avatars, dir / "a.vdb");
  openvdb::initialize();
  openvdb::io::File file((dir / "a.vdb").string());
  file.open();
  openvdb::GridPtrVecPtr grids = file.getGrids();
  file.close();
  ASSERT_EQ(grids->size(), 2u);
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->getName(), "grain_3");
  EXPECT_EQ(grid->getGridClass(), openvdb::GRID_LEVEL_SET);
  // At world points near the surface of sphere 3, the grid's value is the distance.
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
  // (Directions off the axes: along an axis the voxelised ball ends half a voxel short.)
  for (const Eigen::Vector3d& dir3 :
       {Eigen::Vector3d(-0.48, 0.6, -0.64), Eigen::Vector3d(-0.6, -0.8, 0),
        Eigen::Vector3d(0, 0.6, -0.8)}) {
    for (const double r : {7.0, 8.0, 9.0}) {
      const Eigen::Vector3d x = voxel * (Eigen::Vector3d(13, 12.5, 12.7) + r * dir3);
      const double phi = sampler.wsSample(openvdb::Vec3d(x[0], x[1], x[2]));
      EXPECT_NEAR(phi / voxel, r - 8, 0.35) << "r " << r;
    }
  }
  // Deep inside the band's reach the flood fill gives the inside value.
  const Eigen::Vector3d centre = voxel * Eigen::Vector3d(13, 12.5, 12.7);
  EXPECT_LT(sampler.wsSample(openvdb::Vec3d(centre[0], centre[1], centre[2])), 0);
}

TEST(Contraction, OverlappingSpheresAreShrunkUntilWithinTheLimit) {
  const Built& b = built();
  AvatarSet avatars = b.build.avatars;
  // Touching as segmented: no contraction.
  const auto none = avatar::contract_overlapping(avatars, b.contacts, 0.05);
  EXPECT_TRUE(none.contracted.empty());
  EXPECT_LT(none.worst_overlap_before, 0.3 * voxel);
  // Push sphere 8 two voxels into sphere 3: the penetration is the lens depth, and
  // contraction brings it under 5 % of the smaller radius.
  avatars.center_of_mass[1][0] -= 2 * voxel;
  const double depth = std::max(avatar::penetration(avatars.view(0), avatars.view(1)),
                                avatar::penetration(avatars.view(1), avatars.view(0)));
  EXPECT_NEAR(depth / voxel, 2.0, 0.4);
  const double mass_before = avatars.mass[0];
  const auto result = avatar::contract_overlapping(avatars, b.contacts, 0.05);
  EXPECT_EQ(result.contracted, (std::vector<std::uint32_t>{3, 8}));
  EXPECT_LE(result.worst_overlap_after, 0.05 * 7 * voxel + 0.05 * voxel);
  const double scale = avatars.grid_spacing[0] / b.build.avatars.grid_spacing[0];
  EXPECT_LT(scale, 1);
  EXPECT_NEAR(avatars.mass[0] / mass_before, scale * scale * scale, 1e-9);
}

}  // namespace
}  // namespace burrow
