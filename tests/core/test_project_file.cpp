#include <gtest/gtest.h>

#include <hdf5.h>
#include <limits>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/tunnel/straight_segments.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

class ProjectFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("burrow-project-test-" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  [[nodiscard]] fs::path file(const std::string& name) const { return dir_ / name; }
  [[nodiscard]] std::size_t entries() const {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

// A project in which every field of every type holds a distinct, non-default value.
Project full_project(std::size_t grains, std::size_t nodes_per_grain, std::int64_t grid) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v3 = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  auto q4 = [&] { return Quat{u(rng), u(rng), u(rng), u(rng)}; };

  Project p;
  p.name = "round trip ü";
  p.container = {{0.04, 0.05, 0.001}, 0.035, 0.049, 0.114};
  p.porosity.window = 5e-3;
  p.porosity.step = {4.97e-3, 4.97e-3, 5.04e-3};
  p.porosity.dims = {2, 1, 2};
  p.porosity.origin = {1e-3, 2e-3, 3e-3};
  p.porosity.porosity = {0.4f, std::numeric_limits<float>::quiet_NaN(), 0.38f, 0.41f};
  p.porosity.bulk = 0.397;
  p.porosity.sand_top_z = 0.09;
  p.parameters.dem.friction = 0.5;
  p.parameters.seed = 99;

  Scan ref;
  ref.name = "hr";
  ref.role = ScanRole::reference;
  ref.volume = Volume::allocate({5, 4, 3}, {7e-5, 7e-5, 7e-5}, VoxelType::uint16);
  for (auto& x : ref.volume.as<std::uint16_t>()) {
    x = static_cast<std::uint16_t>(rng() & 0xFFFF);
  }
  ref.volume.origin = v3();
  Scan frame;
  frame.name = "frame-003";
  frame.frame_index = 3;
  frame.time_minutes = 30.5;
  frame.volume.dims = {1000, 1000, 800};
  frame.volume.spacing = {1.4e-4, 1.4e-4, 1.4e-4};
  frame.volume.type = VoxelType::float32;
  frame.volume.source_path = "/data/frames/frame-003.tif";
  frame.volume.source_checksum = "sha256:abc";
  frame.to_reference = {q4(), v3()};
  frame.registration_residual_voxels = 0.2;
  p.scans = {ref, frame};

  GrainTable& t = p.grains;
  t.resize(grains);
  for (std::size_t r = 0; r < grains; ++r) {
    t.id[r] = static_cast<std::uint32_t>(r + 1);
    t.voxel_count[r] = static_cast<std::int64_t>(rng() % 100000);
    t.volume[r] = 1 + u(rng);  // sizes are at least 0 (the loader checks)
    t.centroid[r] = v3();
    t.principal_inertia[r] = v3();
    t.orientation[r] = q4();
    t.radius[r] = 1 + u(rng);
    t.equivalent_radius[r] = 1 + u(rng);
    t.bounding_box[r] = {1, 2, 3, 4, 5, static_cast<std::int64_t>(r)};
    t.flags[r] = static_cast<std::uint32_t>(r % 32);
  }

  std::vector<float> phi(static_cast<std::size_t>(grid * grid * grid));
  std::vector<std::array<float, 3>> nodes(nodes_per_grain);
  for (std::size_t r = 0; r < grains; ++r) {
    // On the file's quantisation lattice (1/512 of the 0.1 mm cell), within ±10 cells, so
    // that a round trip is exact; QuantisedLevelSets checks arbitrary values.
    for (auto& x : phi) {
      x = static_cast<float>(std::round((u(rng) - 0.5) * 10240)) * static_cast<float>(1e-4 / 512);
    }
    for (auto& n : nodes) {
      n = {float(u(rng)), float(u(rng)), float(u(rng))};
    }
    p.avatars.append(t.id[r], {grid, grid, grid}, 1e-4, v3(), phi, nodes, u(rng), v3(), v3(), q4());
  }

  p.excavation.frame_indices = {1, 2, 4};
  p.excavation.frame_times_minutes = {10, 20, 40};
  p.excavation.removal_frame.assign(grains, Excavation::never_removed);
  p.excavation.moved.assign(grains, 0);
  if (grains > 2) {
    p.excavation.removal_frame[1] = 2;
    p.excavation.moved[2] = 1;
  }

  Tunnel tunnel;
  tunnel.id = 4;
  tunnel.locked = true;
  tunnel.knots = {v3(), v3(), v3()};
  tunnel.samples = {{0, v3(), v3(), 0.5, 0.002, 1.5, 0.0021, 0.0024, 3},
                    {0.01, v3(), v3(), 0.7, 0.003, 2.5, 0.0032, 0.0035, 0}};
  // Straight stretches are derived from the samples when a project is read.
  tunnel.segments =
      tunnel::straight_segments(tunnel.samples, p.parameters.tunnel.straight_tolerance_mm * 1e-3,
                                p.parameters.tunnel.min_straight_mm * 1e-3);
  tunnel.surface_grains = {1, 2, 3};
  tunnel.surface_offsets = {0, 1, 3};
  p.tunnels = {tunnel, Tunnel{}};

  SimulationFrame f;
  f.frame_index = 2;
  f.grain_rows = {0, 1};
  f.position = {v3(), v3()};
  f.orientation = {q4(), q4()};
  f.velocity = {v3(), v3()};
  f.angular_velocity = {v3(), v3()};
  f.contacts = {{0, 1, v3(), v3(), v3()}, {1, ContactRecord::wall_contact, v3(), v3(), v3()}};
  f.bonds = {{0, 1, false, v3(), v3(), v3()}};
  f.kinetic_energy = 1e-9;
  f.unbalanced_force_ratio = 0.003;
  f.steps = 123456;
  f.time_step = 2e-6;
  p.simulation_frames = {f, SimulationFrame{}};

  p.provenance = {
      {"segment", "0.1.0", "2026-12-13T00:00:00Z", "seed = 1\n", {"a.tif sha256:1", "b"}},
      {"track", "0.1.0", "2026-12-13T01:00:00Z", "", {}}};
  return p;
}

TEST_F(ProjectFile, RoundTripPreservesEveryType) {
  const Project original = full_project(50, 20, 4);
  io::save_project(original, file("p.burrow"));
  const Project loaded = io::load_project(file("p.burrow"));
  EXPECT_EQ(loaded.name, original.name);
  EXPECT_EQ(loaded.container, original.container);
  EXPECT_TRUE(loaded.porosity == original.porosity);  // NaN windows included
  EXPECT_TRUE(original.porosity.measured());
  EXPECT_EQ(loaded.scans, original.scans);
  EXPECT_EQ(loaded.grains, original.grains);
  EXPECT_EQ(loaded.avatars, original.avatars);
  EXPECT_EQ(loaded.excavation, original.excavation);
  EXPECT_EQ(loaded.tunnels, original.tunnels);
  EXPECT_EQ(loaded.simulation_frames, original.simulation_frames);
  EXPECT_EQ(loaded.parameters, original.parameters);
  EXPECT_EQ(loaded.provenance, original.provenance);
  EXPECT_EQ(loaded, original);
  EXPECT_EQ(entries(), 1u) << "the temporary file must be gone after a save";
}

TEST_F(ProjectFile, EmptyProjectRoundTrips) {
  io::save_project(Project{}, file("empty.burrow"));
  EXPECT_EQ(io::load_project(file("empty.burrow")), Project{});
}

TEST_F(ProjectFile, SixtyThousandGrainsRoundTrip) {
  const Project original = full_project(60000, 8, 2);
  io::save_project(original, file("big.burrow"));
  const Project loaded = io::load_project(file("big.burrow"));
  EXPECT_EQ(loaded.grains, original.grains);
  EXPECT_EQ(loaded.avatars, original.avatars);
  const auto summary = io::summarize_project(file("big.burrow"));
  EXPECT_EQ(summary.grains, 60000u);
  EXPECT_EQ(summary.avatars, 60000u);
  EXPECT_EQ(summary.avatar_nodes, 480000u);
  EXPECT_EQ(summary.removed_grains, 1u);
  EXPECT_EQ(summary.tunnels, 2u);
  EXPECT_EQ(summary.simulation_frames, 2u);
  EXPECT_EQ(summary.stages, (std::vector<std::string>{"segment", "track"}));
}

std::string load_error(const fs::path& path) {
  try {
    (void)io::load_project(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST_F(ProjectFile, MissingFileIsNamed) {
  const std::string message = load_error(file("nope.burrow"));
  EXPECT_NE(message.find("nope.burrow"), std::string::npos) << message;
  EXPECT_NE(message.find("no such file"), std::string::npos) << message;
}

TEST_F(ProjectFile, NonHdf5FileIsRefused) {
  std::ofstream(file("text.burrow")) << "this is not HDF5\n";
  const std::string message = load_error(file("text.burrow"));
  EXPECT_NE(message.find("text.burrow"), std::string::npos) << message;
  EXPECT_NE(message.find("not a Burrow project"), std::string::npos) << message;
}

TEST_F(ProjectFile, ForeignHdf5FileIsRefused) {
  const hid_t f = H5Fcreate(file("foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t n = 3;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t set =
      H5Dcreate2(f, "data", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(f);
  const std::string message = load_error(file("foreign.h5"));
  EXPECT_NE(message.find("foreign.h5"), std::string::npos) << message;
  EXPECT_NE(message.find("HDF5 file but not a Burrow project"), std::string::npos) << message;
}

TEST_F(ProjectFile, TruncatedFileIsRefused) {
  io::save_project(full_project(2000, 10, 3), file("whole.burrow"));
  const auto size = fs::file_size(file("whole.burrow"));
  for (const double keep : {0.5, 0.9, 0.999}) {
    fs::copy_file(file("whole.burrow"), file("cut.burrow"), fs::copy_options::overwrite_existing);
    fs::resize_file(file("cut.burrow"), static_cast<std::uintmax_t>(double(size) * keep));
    const std::string message = load_error(file("cut.burrow"));
    EXPECT_NE(message.find("cut.burrow"), std::string::npos) << keep << ": " << message;
    EXPECT_THROW((void)io::summarize_project(file("cut.burrow")), FileError);
  }
}

// A project that would feed the simulation two grains at one id, a NaN centroid or a
// contact with a grain it does not have is refused when loaded, naming the grain.
TEST_F(ProjectFile, DuplicateIdsNonFiniteCentroidsAndDanglingContactsAreRefused) {
  const auto refused = [&](Project p, const std::string& expected) {
    // Saving does not judge the content (the writer's own checks are about array shapes).
    io::save_project(p, file("bad.burrow"));
    const std::string message = load_error(file("bad.burrow"));
    EXPECT_NE(message.find("bad.burrow"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  Project twice = full_project(20, 4, 3);
  twice.grains.id[7] = twice.grains.id[3];
  refused(twice, "grain id 4 appears twice (rows 3 and 7)");
  Project nan = full_project(20, 4, 3);
  nan.grains.centroid[5][1] = std::numeric_limits<double>::quiet_NaN();
  refused(nan, "grain 6 (row 5) has a centroid that is not a finite number");
  Project dangling = full_project(20, 4, 3);
  dangling.contacts.pairs.push_back({2, 999});
  dangling.contacts.area.push_back(1e-8);
  refused(dangling, "names grain 999, which is not in /grains");
  Project negative = full_project(20, 4, 3);
  negative.grains.radius[2] = -1e-3;
  refused(negative, "/grains/radius_m: grain 3 (row 2) has -0.001");
  for (const std::int32_t frame : {999, -999}) {
    Project removed = full_project(20, 4, 3);
    removed.excavation.removal_frame[4] = frame;
    refused(removed, "/excavation/removal_frame: row 4 is " + std::to_string(frame));
  }
  Project flat = full_project(20, 4, 3);
  flat.scans.front().volume.spacing[2] = 0;
  refused(flat, "has a voxel size of 0.000000 mm along z");
  Project fine = full_project(20, 4, 3);
  io::save_project(fine, file("fine.burrow"));
  EXPECT_NO_THROW((void)io::load_project(file("fine.burrow")));
}

// Writes `bytes` at `offset` of a file, in place.
void overwrite(const fs::path& path, std::uint64_t offset, const std::string& bytes) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Makes a project look written before seals (a user block of zeros), for tests that edit
// it with HDF5 to make a file Burrow would not write.
void forget_seal(const fs::path& path) {
  overwrite(path, 0, std::string(512, '\0'));
}

std::string noise(std::size_t bytes) {
  std::mt19937 rng(3);
  std::string text(bytes, '\0');
  for (char& c : text)
    c = static_cast<char>(rng());
  return text;
}

// 64 KB of random bytes written into the middle of a project (a disk, a copy, a stray
// program): the seal refuses it before HDF5 reads it (a damaged object header can make
// HDF5 1.10 read out of bounds: found by fuzz_project_file), and in a file without a seal
// the datasets' checksums refuse it instead of reading noise.
TEST_F(ProjectFile, BytesDamagedAfterTheSaveAreCaughtByTheSealAndTheChecksums) {
  const Project p = full_project(2000, 100, 10);
  io::save_project(p, file("p.burrow"));
  std::string seal(512, '\0');
  std::ifstream(file("p.burrow"), std::ios::binary).read(seal.data(), 512);
  EXPECT_EQ(seal.substr(0, 20), "BURROW-SEAL 1\nbytes ");
  const auto size = fs::file_size(file("p.burrow"));
  overwrite(file("p.burrow"), size / 2, noise(65536));
  ASSERT_EQ(fs::file_size(file("p.burrow")), size);
  std::string message = load_error(file("p.burrow"));
  EXPECT_NE(message.find("p.burrow': changed since Burrow saved it"), std::string::npos) << message;
  forget_seal(file("p.burrow"));
  message = load_error(file("p.burrow"));
  EXPECT_NE(message.find("p.burrow"), std::string::npos) << message;
  EXPECT_NE(message.find("does not match its checksum"), std::string::npos) << message;

  // One byte, anywhere after the seal; a truncation; a damaged seal.
  io::save_project(p, file("p.burrow"));
  overwrite(file("p.burrow"), size - 1, std::string(1, '\x5a'));
  EXPECT_NE(load_error(file("p.burrow")).find("changed since Burrow saved it"), std::string::npos);
  io::save_project(p, file("p.burrow"));
  fs::resize_file(file("p.burrow"), size - 4096);
  message = load_error(file("p.burrow"));
  EXPECT_NE(message.find("has " + std::to_string(size - 4096) + " bytes, but was saved with " +
                         std::to_string(size) + " (truncated"),
            std::string::npos)
      << message;
  io::save_project(p, file("p.burrow"));
  overwrite(file("p.burrow"), 20, "x");
  EXPECT_NE(load_error(file("p.burrow")).find("its seal (the first 512 bytes) is damaged"),
            std::string::npos);
  // A file without a seal (written before seals) loads as it did.
  io::save_project(p, file("p.burrow"));
  forget_seal(file("p.burrow"));
  EXPECT_EQ(io::load_project(file("p.burrow")), p);
}

// An edit made on purpose with HDF5 breaks the seal; reseal_project accepts it once the
// file passes every other check, and refuses a file that does not.
TEST_F(ProjectFile, ResealAcceptsAnEditThatLoads) {
  const Project p = full_project(10, 4, 2);
  io::save_project(p, file("p.burrow"));
  {
    const hid_t f = H5Fopen(file("p.burrow").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Ldelete(f, "tunnels", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  EXPECT_NE(load_error(file("p.burrow")).find("reseal it"), std::string::npos);
  io::reseal_project(file("p.burrow"));
  EXPECT_TRUE(io::load_project(file("p.burrow")).tunnels.empty());

  io::save_project(p, file("q.burrow"));
  overwrite(file("q.burrow"), fs::file_size(file("q.burrow")) / 2, noise(4096));
  EXPECT_THROW(io::reseal_project(file("q.burrow")), FileError);
  EXPECT_NE(load_error(file("q.burrow")).find("changed since Burrow saved it"), std::string::npos);
}

TEST_F(ProjectFile, NewerSchemaIsRefusedWithTheReason) {
  io::save_project(Project{}, file("new.burrow"));
  const hid_t f = H5Fopen(file("new.burrow").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(f, "schema_version", H5P_DEFAULT);
  const std::int64_t future = io::project_schema_version + 1;
  H5Awrite(attribute, H5T_NATIVE_INT64, &future);
  H5Aclose(attribute);
  H5Fclose(f);
  forget_seal(file("new.burrow"));
  const std::string message = load_error(file("new.burrow"));
  EXPECT_NE(message.find("schema " + std::to_string(future)), std::string::npos) << message;
  EXPECT_NE(message.find("update Burrow"), std::string::npos) << message;
}

TEST_F(ProjectFile, FailedSaveLeavesTheOldFileAndNoTemporary) {
  const Project first = full_project(10, 4, 2);
  io::save_project(first, file("p.burrow"));
  Project broken = first;
  broken.grains.volume.pop_back();  // inconsistent: refused before writing
  EXPECT_THROW(io::save_project(broken, file("p.burrow")), FileError);
  Project nan_parameters = first;
  nan_parameters.parameters.dem.friction = std::nan("");
  EXPECT_THROW(io::save_project(nan_parameters, file("p.burrow")), ParameterError);
  EXPECT_EQ(io::load_project(file("p.burrow")), first);
  EXPECT_EQ(entries(), 1u);
}

TEST_F(ProjectFile, SaveIntoMissingDirectoryFailsCleanly) {
  EXPECT_THROW(io::save_project(Project{}, file("no/such/dir/p.burrow")), FileError);
}

TEST_F(ProjectFile, CancelledSaveLeavesTheTargetUntouched) {
  const Project first = full_project(10, 4, 2);
  io::save_project(first, file("p.burrow"));
  CancelToken token;
  token.request();
  EXPECT_THROW(io::save_project(full_project(20, 4, 2), file("p.burrow"), Progress(nullptr, token)),
               Cancelled);
  EXPECT_EQ(io::load_project(file("p.burrow")), first);
  EXPECT_EQ(entries(), 1u);
}

}  // namespace
}  // namespace burrow

namespace burrow {
namespace {

TEST_F(ProjectFile, QuantisedLevelSetsAreWithinAThousandthOfACell) {
  // φ is stored as int16 in 1/512 of each avatar's cell: any value within ±64 cells comes
  // back within 1/1024 cell; farther values are clamped there.
  Project p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-60, 60);
  std::vector<float> phi(4 * 5 * 6);
  const double spacing = 2.3e-5;
  for (auto& x : phi)
    x = static_cast<float>(u(rng) * spacing);
  phi[7] = static_cast<float>(100 * spacing);
  const std::vector<std::array<float, 3>> nodes{{0, 0, 0}, {1e-5f, 0, 0}};
  p.avatars.append(1, {4, 5, 6}, spacing, {0, 0, 0}, phi, nodes, 1e-6, {0, 0, 0}, {1, 1, 1},
                   {1, 0, 0, 0});
  io::save_project(p, file("q.burrow"));
  const Project back = io::load_project(file("q.burrow"));
  ASSERT_EQ(back.avatars.phi.size(), phi.size());
  for (std::size_t i = 0; i < phi.size(); ++i) {
    if (i == 7)
      EXPECT_NEAR(back.avatars.phi[i], 32767.0 / 512 * spacing, 1e-3 * spacing);
    else
      EXPECT_NEAR(back.avatars.phi[i], phi[i], spacing / 1024 * 1.001);
  }
  // Files written before quantisation hold float32 phi_m: they still load.
  const hid_t f = H5Fopen(file("q.burrow").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Ldelete(f, "avatars/phi_q", H5P_DEFAULT), 0);
  const hsize_t n = phi.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, "avatars/phi_m", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT,
                             H5P_DEFAULT);
  ASSERT_GE(H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, phi.data()), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
  forget_seal(file("q.burrow"));
  EXPECT_EQ(io::load_project(file("q.burrow")).avatars.phi, p.avatars.phi);
}

TEST(Provenance, AStageIsStaleWhenAnInputRanAfterItAndStalenessPropagates) {
  Project p;
  const auto stamp = [&](const std::string& stage, const std::string& when,
                         std::vector<std::string> inputs) {
    Provenance record = make_provenance(stage, p.parameters, std::move(inputs));
    record.created_utc = when;
    p.set_provenance(record);
  };
  stamp("segment", "2026-01-01T10:00:00Z", {"/data/scan.tif sha256:00"});
  stamp("track", "2026-01-01T11:00:00Z", {"stage:segment"});
  stamp("tunnels", "2026-01-01T12:00:00Z", {"stage:track"});
  stamp("simulate", "2026-01-01T13:00:00Z", {"stage:segment", "stage:track"});
  EXPECT_TRUE(p.stale_stages().empty());
  // Tracking again makes the tunnels and the simulation out of date, not the segmentation.
  stamp("track", "2026-01-01T14:00:00Z", {"stage:segment"});
  EXPECT_EQ(p.stale_stages(), (std::vector<std::string>{"tunnels", "simulate"}));
  // Segmenting again: everything downstream, through track, which itself is stale.
  stamp("tunnels", "2026-01-01T15:00:00Z", {"stage:track"});
  stamp("segment", "2026-01-01T16:00:00Z", {"/data/scan.tif sha256:00"});
  EXPECT_EQ(p.stale_stages(), (std::vector<std::string>{"track", "tunnels", "simulate"}));
}

}  // namespace
}  // namespace burrow
