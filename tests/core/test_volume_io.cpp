#include <gtest/gtest.h>
#include <sys/stat.h>
#include <tiffio.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/io/volume_io.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

class VolumeIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("burrow-volume-test-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

Volume random_volume(VoxelType type, Index3 dims, std::uint64_t seed = 3) {
  Volume v = Volume::allocate(dims, {7e-5, 8e-5, 9e-5}, type);
  v.origin = {1e-3, -2e-3, 5e-4};
  std::mt19937_64 rng(seed);
  for (auto& b : v.voxels)
    b = static_cast<std::byte>(rng() & 0xFF);
  if (type == VoxelType::float32) {
    for (auto& f : v.as<float>())
      f = static_cast<float>(rng() % 100000) / 7.0f;  // no NaN patterns
  }
  return v;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST_F(VolumeIo, EveryFormatAndTypeRoundTrips) {
  const std::vector<std::string> targets = {"stack.tif", "slices", "volume.raw", "volume.h5"};
  for (VoxelType type :
       {VoxelType::uint8, VoxelType::uint16, VoxelType::float32, VoxelType::uint32}) {
    const Volume original = random_volume(type, {13, 7, 5});
    for (const auto& name : targets) {
      const fs::path path = dir_ / (std::string(voxel_type_name(type)) + "-" + name);
      io::write_volume(original, path);
      const io::VolumeInfo info = io::probe_volume(path);
      EXPECT_EQ(info.dims, original.dims) << path;
      EXPECT_EQ(info.type, type) << path;
      ASSERT_TRUE(info.spacing.has_value()) << path;
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR((*info.spacing)[d], original.spacing[d], 1e-12) << path;
      const Volume back = io::read_volume(path);
      EXPECT_EQ(back.voxels, original.voxels) << path;
      if (name == "volume.raw" || name == "volume.h5") {  // TIFF descriptions carry no origin
        for (int d = 0; d < 3; ++d)
          EXPECT_NEAR(back.origin[d], original.origin[d], 1e-15) << path;
      }
    }
  }
}

TEST_F(VolumeIo, BigTiffRoundTripsAndSlicesStreamInAnyOrder) {
  const Volume original = random_volume(VoxelType::uint16, {31, 17, 9});
  io::WriteOptions options;
  options.big_tiff = true;
  io::write_volume(original, dir_ / "big.tif", options);
  auto reader = io::open_volume(dir_ / "big.tif");
  EXPECT_TRUE(reader->info().big_tiff);
  std::vector<std::byte> slice(reader->info().slice_bytes());
  for (std::int64_t z : {8, 0, 3, 4, 2, 8}) {
    reader->read_slice(z, slice);
    EXPECT_EQ(0, std::memcmp(slice.data(), original.voxels.data() + z * slice.size(), slice.size()))
        << z;
  }
}

TEST_F(VolumeIo, TiffWithoutVoxelSizeNeedsOne) {
  const fs::path path = dir_ / "plain.tif";
  {
    TIFF* t = TIFFOpen(path.c_str(), "w");
    std::vector<std::uint8_t> row(8, 7);
    for (int page = 0; page < 2; ++page) {
      TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 8u);
      TIFFSetField(t, TIFFTAG_IMAGELENGTH, 4u);
      TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
      TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
      TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
      for (std::uint32_t y = 0; y < 4; ++y)
        TIFFWriteScanline(t, row.data(), y, 0);
      TIFFWriteDirectory(t);
    }
    TIFFClose(t);
  }
  EXPECT_FALSE(io::probe_volume(path).spacing.has_value());
  const std::string message = error_of([&] { (void)io::read_volume(path); });
  EXPECT_NE(message.find("plain.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("voxel size"), std::string::npos) << message;
  io::ReadOptions options;
  options.voxel_size_mm = 0.07;
  const Volume v = io::read_volume(path, options);
  EXPECT_EQ(v.dims, (Index3{8, 4, 2}));
  EXPECT_NEAR(v.spacing[2], 7e-5, 1e-15);
  options.voxel_size_mm = 0.0;
  EXPECT_NE(error_of([&] { (void)io::read_volume(path, options); }).find("voxel size 0"),
            std::string::npos);
  // A streamed scan needs its voxel size as much.
  EXPECT_NE(error_of([&] { (void)io::open_scan(path); }).find("voxel size"), std::string::npos);
  options.voxel_size_mm = 0.07;
  EXPECT_NEAR(io::open_scan(path, options).spacing[0], 7e-5, 1e-15);
}

TEST_F(VolumeIo, TruncatedTiffIsRefused) {
  const Volume original = random_volume(VoxelType::uint8, {64, 64, 16});
  io::write_volume(original, dir_ / "whole.tif");
  const auto size = fs::file_size(dir_ / "whole.tif");
  for (double keep : {0.3, 0.7, 0.98}) {
    fs::copy_file(dir_ / "whole.tif", dir_ / "cut.tif", fs::copy_options::overwrite_existing);
    fs::resize_file(dir_ / "cut.tif", static_cast<std::uintmax_t>(double(size) * keep));
    const std::string message = error_of([&] { (void)io::read_volume(dir_ / "cut.tif"); });
    EXPECT_NE(message.find("cut.tif"), std::string::npos) << keep << ": " << message;
  }
}

TEST_F(VolumeIo, MismatchedPagesAreRefusedNamingThePage) {
  const fs::path path = dir_ / "mixed.tif";
  TIFF* t = TIFFOpen(path.c_str(), "w");
  std::vector<std::uint8_t> row(16, 1);
  for (std::uint32_t width : {16u, 16u, 12u}) {
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, width);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, 2u);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    for (std::uint32_t y = 0; y < 2; ++y)
      TIFFWriteScanline(t, row.data(), y, 0);
    TIFFWriteDirectory(t);
  }
  TIFFClose(t);
  const std::string message = error_of([&] { (void)io::probe_volume(path); });
  EXPECT_NE(message.find("page 2"), std::string::npos) << message;
  EXPECT_NE(message.find("12×2"), std::string::npos) << message;
}

TEST_F(VolumeIo, UnsupportedCompressionIsRefused) {
  const fs::path path = dir_ / "jp2.tif";
  TIFF* t = TIFFOpen(path.c_str(), "w");
  std::vector<std::uint8_t> data(16, 1);
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 4u);
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, 4u);
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_COMPRESSION, 34712);  // JPEG 2000: not built into Debian's libtiff
  TIFFWriteRawStrip(t, 0, data.data(), 16);
  TIFFWriteDirectory(t);
  TIFFClose(t);
  ASSERT_EQ(TIFFIsCODECConfigured(34712), 0);
  const std::string message = error_of([&] { (void)io::probe_volume(path); });
  EXPECT_NE(message.find("jp2.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("compression 34712"), std::string::npos) << message;
}

TEST_F(VolumeIo, FolderWithAGapOrMixedSlicesIsRefused) {
  const Volume slice = random_volume(VoxelType::uint8, {6, 5, 1});
  fs::create_directories(dir_ / "gap");
  for (int n : {1, 2, 4}) {
    io::write_volume(slice, dir_ / "gap" / ("img" + std::to_string(n) + ".tif"));
  }
  std::string message = error_of([&] { (void)io::probe_volume(dir_ / "gap"); });
  EXPECT_NE(message.find("gap"), std::string::npos) << message;
  EXPECT_NE(message.find("3 is missing"), std::string::npos) << message;

  fs::create_directories(dir_ / "mixed");
  io::write_volume(slice, dir_ / "mixed" / "s0.tif");
  io::write_volume(random_volume(VoxelType::uint8, {7, 5, 1}), dir_ / "mixed" / "s1.tif");
  auto reader = io::open_volume(dir_ / "mixed");
  std::vector<std::byte> buffer(reader->info().slice_bytes());
  message = error_of([&] { reader->read_slice(1, buffer); });
  EXPECT_NE(message.find("s1.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("must match"), std::string::npos) << message;

  fs::create_directories(dir_ / "empty");
  EXPECT_NE(error_of([&] { (void)io::probe_volume(dir_ / "empty"); }).find("no numbered"),
            std::string::npos);

  // A folder of 3D stacks is not a folder of slices (page 0 of each would be read).
  fs::create_directories(dir_ / "stacks");
  io::write_volume(random_volume(VoxelType::uint8, {7, 5, 3}), dir_ / "stacks" / "s0.tif");
  io::write_volume(random_volume(VoxelType::uint8, {7, 5, 3}), dir_ / "stacks" / "s1.tif");
  message = error_of([&] { (void)io::probe_volume(dir_ / "stacks"); });
  EXPECT_NE(message.find("s0.tif' holds more than one page (a 3D stack)"), std::string::npos)
      << message;

  // A pipe is refused without being opened: open() would wait for a writer, deaf to Ctrl-C.
  ASSERT_EQ(::mkfifo((dir_ / "pipe.tif").c_str(), 0600), 0);
  message = error_of([&] { (void)io::probe_volume(dir_ / "pipe.tif"); });
  EXPECT_NE(message.find("not a regular file"), std::string::npos) << message;
}

TEST_F(VolumeIo, RawSizeAndOverflowAreChecked) {
  const Volume original = random_volume(VoxelType::uint16, {10, 10, 10});
  io::write_volume(original, dir_ / "v.raw");
  fs::resize_file(dir_ / "v.raw", 1999);
  std::string message = error_of([&] { (void)io::probe_volume(dir_ / "v.raw"); });
  EXPECT_NE(message.find("1999 bytes, expected 2000"), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;

  std::ofstream(dir_ / "huge.raw") << "x";
  std::ofstream(dir_ / "huge.raw.json")
      << R"({"dims": [4000000000, 4000000000, 4000000000], "type": "uint8"})";
  message = error_of([&] { (void)io::probe_volume(dir_ / "huge.raw"); });
  EXPECT_NE(message.find("expected at most 65536×65536 voxels a slice"), std::string::npos)
      << message;
  // A header of 100,000 × 100,000 pixels is refused before anything is allocated.
  std::ofstream(dir_ / "wide.raw.json")
      << R"({"dims": [100000, 100000, 1], "type": "uint16", "voxel_size_mm": [0.07, 0.07, 0.07]})";
  std::ofstream(dir_ / "wide.raw") << "x";
  message = error_of([&] { (void)io::probe_volume(dir_ / "wide.raw"); });
  EXPECT_NE(message.find("100000×100000×1"), std::string::npos) << message;
  // Voxel sizes no scanner has.
  io::write_volume(original, dir_ / "good.raw");
  for (const double mm : {1e300, 1e-300, -0.07})
    EXPECT_NE(error_of([&] {
                (void)io::probe_volume(dir_ / "good.raw", io::ReadOptions{.voxel_size_mm = mm});
              }).find("expected between 1e-05 and 100 mm"),
              std::string::npos)
        << mm;

  std::ofstream(dir_ / "bad.raw") << "x";
  std::ofstream(dir_ / "bad.raw.json") << R"({"dims": [1, 1], "type": "uint8"})";
  EXPECT_NE(error_of([&] { (void)io::probe_volume(dir_ / "bad.raw"); }).find("3 values"),
            std::string::npos);
  // Found by fuzz_raw_volume: a fractional or huge count was converted to int64 (0.5 became
  // 0; 5e22 is undefined behaviour).
  for (const char* dims : {"[2, 0.5, 1]", "[2, 5e22, 1]", "[2, 18446744073709551615, 1]"}) {
    std::ofstream(dir_ / "bad.raw.json") << R"({"type": "uint8", "dims": )" << dims << "}";
    message = error_of([&] { (void)io::probe_volume(dir_ / "bad.raw"); });
    EXPECT_NE(message.find("\"dims\" holds"), std::string::npos) << message;
    EXPECT_NE(message.find("expected a whole number"), std::string::npos) << message;
  }
  std::ofstream(dir_ / "bad.raw.json")
      << R"({"type": "uint8", "dims": [1, 1, 1], "header_bytes": 0.5})";
  EXPECT_NE(error_of([&] {
              (void)io::probe_volume(dir_ / "bad.raw");
            }).find("\"header_bytes\" holds 0.5"),
            std::string::npos);
}

TEST_F(VolumeIo, BigEndianRawIsSwapped) {
  std::ofstream(dir_ / "be.raw", std::ios::binary).write("\x01\x02\x03\x04", 4);
  std::ofstream(dir_ / "be.raw.json")
      << R"({"dims": [2, 1, 1], "type": "uint16", "endianness": "big", "voxel_size_mm": [1, 1, 1]})";
  const Volume v = io::read_volume(dir_ / "be.raw");
  EXPECT_EQ(v.as<std::uint16_t>()[0], 0x0102);
  EXPECT_EQ(v.as<std::uint16_t>()[1], 0x0304);
}

TEST_F(VolumeIo, FailedOrAbandonedWritesLeaveNothing) {
  const Volume original = random_volume(VoxelType::uint8, {8, 8, 4});
  io::VolumeInfo geometry;
  geometry.dims = original.dims;
  geometry.type = original.type;
  geometry.spacing = original.spacing;
  for (const std::string name : {"a.tif", "b.raw", "c.h5", "d"}) {
    {
      auto writer = io::create_volume(dir_ / name, geometry);
      writer->write_slice(std::span<const std::byte>(original.voxels).subspan(0, 64));
      EXPECT_THROW(writer->finish(), FileError);  // 1 of 4 slices
    }
    EXPECT_TRUE(fs::is_empty(dir_)) << name << ": " << fs::directory_iterator(dir_)->path();
  }
  EXPECT_NE(
      error_of([&] { io::write_volume(original, dir_ / "x.png"); }).find("unknown volume format"),
      std::string::npos);
}

TEST_F(VolumeIo, Hdf5DatasetIsFoundByName) {
  const Volume original = random_volume(VoxelType::float32, {5, 4, 3});
  io::WriteOptions w;
  w.hdf5_dataset = "scan";
  io::write_volume(original, dir_ / "f.h5", w);
  io::ReadOptions r;
  r.hdf5_dataset = "scan";
  EXPECT_EQ(io::read_volume(dir_ / "f.h5", r).voxels, original.voxels);
  EXPECT_NE(error_of([&] { (void)io::read_volume(dir_ / "f.h5"); }).find("no dataset 'volume'"),
            std::string::npos);
}

}  // namespace
}  // namespace burrow

#include "burrow/io/scan_files.h"

namespace burrow {
namespace {

// A project moved with its scans: the stored path no longer exists, the file is found in
// the project's folder tree; its voxels come back with the stored geometry.
TEST_F(VolumeIo, AMovedScanIsFoundBesideTheProject) {
  Volume original = random_volume(VoxelType::uint16, {9, 8, 7});
  original.spacing = {7e-5, 7e-5, 7e-5};
  fs::create_directories(dir_ / "experiment");
  io::write_volume(original, dir_ / "experiment" / "scan-hr.tif");
  Scan scan;
  scan.name = "scan-hr.tif";
  scan.volume = original;
  scan.volume.voxels = {};
  scan.volume.source_path = "/nowhere/else/scan-hr.tif";
  const fs::path project = dir_ / "demo.burrow";
  EXPECT_EQ(io::locate_scan_file(scan.volume, project), dir_ / "experiment" / "scan-hr.tif");
  const Volume loaded = io::load_scan_voxels(scan, project);
  EXPECT_EQ(loaded.dims, original.dims);
  EXPECT_EQ(loaded.origin, original.origin);
  EXPECT_EQ(loaded.voxels, original.voxels);

  scan.volume.dims = {9, 8, 6};  // not the scan the project was made from
  EXPECT_NE(error_of([&] { (void)io::load_scan_voxels(scan, project); }).find("9×8×7 voxels"),
            std::string::npos);
  scan.volume.source_path = "/nowhere/else/missing.tif";
  const std::string missing = error_of([&] { (void)io::locate_scan_file(scan.volume, project); });
  EXPECT_NE(missing.find("'/nowhere/else/missing.tif' not found"), std::string::npos) << missing;
}

// A streamed scan's slabs are the file's voxels at the scan's linear indices, whatever the
// slab; a file replaced by another scan is refused, naming it.
TEST_F(VolumeIo, AStreamedScanReadsTheSlabsAskedFor) {
  for (const VoxelType type : {VoxelType::uint8, VoxelType::uint16, VoxelType::float32}) {
    Volume original = random_volume(type, {11, 7, 9});
    if (type == VoxelType::float32) {  // random bytes could make NaN, which compare unequal
      auto values = original.as<float>();
      for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = float(i) * 0.25f - 40.0f;
    }
    const fs::path path = dir_ / (std::string(voxel_type_name(type)) + ".tif");
    io::write_volume(original, path);
    const Volume streamed = io::open_scan(path);
    EXPECT_FALSE(streamed.in_memory());
    EXPECT_EQ(streamed.dims, original.dims);
    EXPECT_EQ(streamed.type, type);
    EXPECT_EQ(streamed.source_path, path.string());
    io::ScanSlabs from_file(streamed), from_memory(original);
    EXPECT_TRUE(from_file.streamed());
    EXPECT_FALSE(from_memory.streamed());
    for (const auto& [z0, z1] :
         {std::pair{0, 9}, std::pair{3, 4}, std::pair{5, 9}, std::pair{0, 2}}) {
      const io::SlabView a = from_file.slices(z0, z1), b = from_memory.slices(z0, z1);
      ASSERT_EQ(a.first, std::size_t(z0) * 77);
      ASSERT_EQ(a.count, std::size_t(z1 - z0) * 77);
      ASSERT_EQ(b.first, a.first);
      for (std::size_t i = a.first; i < a.first + a.count; ++i)
        ASSERT_EQ(a.value(i), original.value(i)) << voxel_type_name(type) << " voxel " << i;
      for (std::size_t i = b.first; i < b.first + b.count; ++i)
        ASSERT_EQ(b.value(i), original.value(i));
    }
    const Volume loaded = io::load_voxels(streamed);
    EXPECT_EQ(loaded.voxels, original.voxels);
    EXPECT_EQ(loaded.spacing, streamed.spacing);  // the scan's, as opened
  }

  const fs::path path = dir_ / "replaced.tif";
  io::write_volume(random_volume(VoxelType::uint8, {11, 7, 9}), path);
  const Volume streamed = io::open_scan(path);
  io::write_volume(random_volume(VoxelType::uint8, {11, 7, 8}), path);
  io::ScanSlabs slabs(streamed);
  const std::string message = error_of([&] { (void)slabs.slices(0, 1); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("expected 11 x 7 x 9"), std::string::npos) << message;
  EXPECT_NE(error_of([&] { (void)io::load_voxels(streamed); }).find("replaced"), std::string::npos);
}

}  // namespace
}  // namespace burrow
