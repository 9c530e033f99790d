#include "fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "burrow/io/volume_io.h"
#include "burrow/synth/starter_sample.h"

namespace burrow::fuzz {

namespace fs = std::filesystem;

namespace {

// Removed when the process exits normally; a crashed run leaves it for the next to reuse
// (the name holds the PID, which the next run does not have).
class ScratchFolder {
 public:
  ScratchFolder() {
    std::error_code ec;
    const fs::path shm = "/dev/shm";
    const fs::path base = fs::is_directory(shm, ec) ? shm : fs::temp_directory_path();
    path_ = base / ("burrow-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

fs::path scratch_file(std::string_view name) {
  static const ScratchFolder folder;  // one per process: libFuzzer calls from one thread
  return folder.path() / fs::path(name);
}

void write_file(const fs::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

void exercise_volume(const fs::path& path, const io::ReadOptions& options) {
  constexpr std::size_t largest_slice_read = std::size_t{64} << 20;
  constexpr std::uint64_t largest_volume_read = std::uint64_t{16} << 20;
  constexpr std::int64_t slices_at_each_end = 16;
  accept_user_errors([&] { (void)io::probe_volume(path, options); });
  accept_user_errors([&] {
    const auto reader = io::open_volume(path, options);
    const io::VolumeInfo& info = reader->info();
    const std::size_t slice_bytes = info.slice_bytes();
    if (slice_bytes > largest_slice_read)
      return;
    std::vector<std::byte> slice(slice_bytes);
    for (std::int64_t z = 0; z < info.dims[2]; ++z) {
      if (z == slices_at_each_end && info.dims[2] > 2 * slices_at_each_end)
        z = info.dims[2] - slices_at_each_end;
      reader->read_slice(z, slice);
    }
    if (static_cast<std::uint64_t>(slice_bytes) * static_cast<std::uint64_t>(info.dims[2]) <=
        largest_volume_read) {
      (void)io::read_volume(path, options);
    }
  });
}

// A small project with something in every group: scan, grains, avatars, contacts,
// excavation, a tunnel and a simulation frame.
burrow::Project small_project() {
  burrow::Project p = burrow::synth::make_starter_project({.container_bottom_radius_mm = 2.0,
                                                           .container_top_radius_mm = 2.2,
                                                           .container_height_mm = 3.0,
                                                           .grain_radius_mm = 0.8,
                                                           .grains = 4,
                                                           .voxel_size_mm = 0.25});
  const auto rows = static_cast<std::uint32_t>(p.grains.size());
  for (std::uint32_t r = 0; r + 1 < rows; ++r) {
    p.contacts.pairs.push_back({p.grains.id[r], p.grains.id[r + 1]});  // by id
    p.contacts.area.push_back(1e-7);
  }
  p.excavation.frame_indices = {1, 2};
  p.excavation.frame_times_minutes = {10, 20};
  p.excavation.removal_frame.assign(rows, burrow::Excavation::never_removed);
  p.excavation.moved.assign(rows, 0);
  p.excavation.removal_frame[0] = 2;
  burrow::Tunnel tunnel;
  tunnel.id = 1;
  tunnel.knots = {{0, 0, 3e-3}, {1e-3, 0, 2e-3}, {2e-3, 0, 1e-3}};
  tunnel.surface_grains = {1};
  tunnel.surface_offsets = {0, 1};
  p.tunnels = {tunnel};
  burrow::SimulationFrame frame;
  frame.frame_index = 1;
  for (std::uint32_t r = 0; r < rows; ++r) {
    frame.grain_rows.push_back(r);
    frame.position.push_back(p.grains.centroid[r]);
    frame.orientation.push_back(p.grains.orientation[r]);
    frame.velocity.push_back({0, 0, 0});
    frame.angular_velocity.push_back({0, 0, 0});
  }
  frame.contacts.push_back({0, 1, {0, 0, 1e-4}, {0, 0, 1e-3}, {0, 0, 5e-4}});
  frame.bonds.push_back({0, 1, true, {0, 0, 1e-5}, {0, 0, 0}, {0, 0, 0}});
  frame.steps = 100;
  frame.time_step = 1e-6;
  p.simulation_frames = {frame};
  return p;
}

}  // namespace burrow::fuzz
