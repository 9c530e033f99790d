// Writes the harnesses' starting corpus: one small, valid file of each kind the readers
// take, made with Burrow's own writers so that the seeds follow the formats as they are.
// Run it again when a format changes: fuzz_make_seeds tests/fuzz/corpus
// (inputs that found a fault are kept beside the seeds, named found-*).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "burrow/io/project_file.h"
#include "burrow/io/removal_import.h"
#include "burrow/io/volume_io.h"
#include "burrow/params/parameters_io.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;
using namespace burrow;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

Volume ramp(Index3 dims, VoxelType type) {
  Volume v = Volume::allocate(dims, {7e-5, 7e-5, 1.4e-4}, type);
  for (std::size_t i = 0; i < v.voxels.size(); ++i)
    v.voxels[i] = static_cast<std::byte>(i * 37 % 251);
  return v;
}

void volume_seeds(const fs::path& corpus, const fs::path& work) {
  const std::pair<const char*, VoxelType> types[] = {
      {"uint8", VoxelType::uint8}, {"uint16", VoxelType::uint16}, {"float32", VoxelType::float32}};
  for (const auto& [name, type] : types) {
    const Volume v = ramp({5, 4, 3}, type);
    const fs::path tif = work / (std::string(name) + ".tif");
    io::write_volume(v, tif);
    write_bytes(corpus / "tiff_volume" / (std::string("seed-") + name + ".tif"), read_bytes(tif));
    io::write_volume(v, tif, {.big_tiff = true});
    write_bytes(corpus / "tiff_volume" / (std::string("seed-big-") + name + ".tif"),
                read_bytes(tif));

    const fs::path h5 = work / (std::string(name) + ".h5");
    io::write_volume(v, h5);
    write_bytes(corpus / "hdf5_volume" / (std::string("seed-") + name + ".h5"), read_bytes(h5));

    const fs::path raw = work / (std::string(name) + ".raw");
    io::write_volume(v, raw);
    const std::string sidecar = read_bytes(raw.string() + ".json");
    std::string input{static_cast<char>(sidecar.size() & 0xFF),
                      static_cast<char>(sidecar.size() >> 8)};
    input += sidecar + read_bytes(raw);
    write_bytes(corpus / "raw_volume" / (std::string("seed-") + name), input);
  }
}

void project_seed(const fs::path& corpus, const fs::path& work) {
  const fs::path path = work / "seed.burrow";
  io::save_project(fuzz::small_project(), path);
  write_bytes(corpus / "project_file" / "seed-small.burrow", read_bytes(path));
}

void text_seeds(const fs::path& corpus) {
  write_bytes(corpus / "parameters" / "seed-defaults.toml", parameters_to_toml(Parameters{}));
  write_bytes(corpus / "parameters" / "seed-short.toml",
              "seed = 7\n[dem]\nfriction = 0.3\ntime_step_factor = 0.1\n[bonds]\nenabled = true\n");
  write_bytes(corpus / "removal_csv" / "seed-csv",
              std::string(1, '\0') +
                  "id,x,y,z,removed_scan\n1,10.5,20,30,-1\n2,11,21.25,31,3\n3,12,22,32,1\n");
  write_bytes(corpus / "removal_csv" / "seed-flags",
              std::string(1, '\1') + "10 20 30\n11 21 31\n12 22 32\n" + std::string(1, '\0') +
                  "0 0 0 1\n0 1 1 1\n0,0,1,1\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_FOLDER\n");
    return 1;
  }
  const fs::path corpus = argv[1];
  const fs::path work = fs::temp_directory_path() / "burrow-fuzz-seeds";
  fs::create_directories(work);
  volume_seeds(corpus, work);
  project_seed(corpus, work);
  text_seeds(corpus);
  fs::remove_all(work);
  std::printf("seeds written to %s\n", corpus.c_str());
  return 0;
}
