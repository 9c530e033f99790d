// Removal data made elsewhere: the plain CSV (the real Experiment 1 data is in that form)
// and the authors' positions + flags format.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "burrow/error.h"
#include "burrow/io/removal_import.h"
#include "scratch_dir.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

const ::testing::Environment* const remove_scratch =
    ::testing::AddGlobalTestEnvironment(new testing::RemoveScratchDir("burrow-removals-"));

fs::path write(const std::string& name, const std::string& text) {
  const fs::path dir = testing::process_scratch_dir("burrow-removals-");
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(RemovalImport, CsvGivesCentroidsInMetresAndFrames) {
  const auto path = write("a.csv", "id,x,y,z,removed_scan\n30,1,2,3,5\n31,10,20,30.5,-1\n");
  const io::RemovalData d = io::read_removal_csv(path, 0.14e-3);
  ASSERT_EQ(d.id, (std::vector<std::uint32_t>{30, 31}));
  EXPECT_NEAR(d.centroid[1][2], 30.5 * 0.14e-3, 1e-15);
  EXPECT_EQ(d.removal_frame, (std::vector<std::int32_t>{5, -1}));
  const Project p = io::project_from_removals(d);
  EXPECT_EQ(p.grains.size(), 2u);
  EXPECT_EQ(p.excavation.frame_indices.size(), 6u);  // frames 0..5
  EXPECT_EQ(p.excavation.removal_frame, d.removal_frame);
  EXPECT_TRUE(p.grains.consistent());
  EXPECT_TRUE(p.excavation.consistent());
}

TEST(RemovalImport, CsvErrorsNameFileAndLine) {
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    const auto path = write("bad.csv", text);
    try {
      (void)io::read_removal_csv(path, 1e-4);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("x,y,z\n", "line 1: expected the header");
  expect_error("id,x,y,z,removed_scan\n1,2,3,4\n", "line 2: 4 fields, expected 5");
  expect_error("id,x,y,z,removed_scan\n1,2,nan,4,1\n", "line 2: 'nan' is not a finite number");
  expect_error("id,x,y,z,removed_scan\n1,2,3,4,1\n1,2,3,4,1\n", "line 3: grain id 1 appears twice");
  expect_error("id,x,y,z,removed_scan\n1,2,3,4,-2\n", "line 2: removed_scan -2; expected -1");
  expect_error("id,x,y,z,removed_scan\n0,2,3,4,1\n", "line 2: id 0; expected a whole number");
  // Past an int32 (it wrapped to −2147483648 and counted as removed) or a plausible series
  // (a project of a million frames).
  expect_error("id,x,y,z,removed_scan\n1,2,3,4,2147483648\n",
               "line 2: removed_scan 2147483648; expected -1 (never removed) or a scan index "
               "from 0 to 10000");
  expect_error("id,x,y,z,removed_scan\n1,2,3,4,1000000\n", "removed_scan 1000000");
  expect_error("id,x,y,z,removed_scan\n1,1e300,3,4,1\n", "line 2: x = 1e300");
  EXPECT_THROW((void)io::read_removal_csv(write("ok.csv", "id,x,y,z,removed_scan\n"), 0),
               ParameterError);
}

TEST(RemovalImport, AuthorsFlagsGiveTheFirstRemovedColumn) {
  const auto positions = write("positions.dat", "1 2 3\n4 5 6\n7 8 9\n");
  const auto flags = write("flags.dat", "0 0 1 1 0\n0 0 0 0 0\n1 1 1 1 0\n");
  // The last column resets to the baseline in the authors' table: drop it.
  const io::RemovalData d = io::read_removal_flags(positions, flags, 1e-4, 4);
  EXPECT_EQ(d.removal_frame, (std::vector<std::int32_t>{2, -1, 0}));
  EXPECT_EQ(d.id, (std::vector<std::uint32_t>{1, 2, 3}));
  // Without dropping it the grains come back, which is refused.
  EXPECT_THROW((void)io::read_removal_flags(positions, flags, 1e-4), FileError);
  const auto short_flags = write("short.dat", "0 0 1 1\n0 0 0 0\n");
  EXPECT_THROW((void)io::read_removal_flags(positions, short_flags, 1e-4), FileError);
}

}  // namespace
}  // namespace burrow
