// The removal importers: the plain CSV (`import --removals`) and the authors' positions
// and flags files (`import --positions --flags`), and the project made of what they read.
// An input's first byte picks the reader; for the authors' format the rest is split at the
// first NUL into the positions and the flags.

#include <algorithm>

#include "burrow/io/removal_import.h"
#include "fuzz_support.h"

namespace {

void make_project(const burrow::io::RemovalData& data) {
  (void)burrow::io::project_from_removals(data);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1)
    return 0;
  const std::span<const std::uint8_t> rest{data + 1, size - 1};
  constexpr double voxel_size = 1.4e-4;
  if (data[0] % 2 == 0) {
    const auto csv = burrow::fuzz::scratch_file("removals.csv");
    burrow::fuzz::write_file(csv, rest);
    burrow::fuzz::accept_user_errors(
        [&] { make_project(burrow::io::read_removal_csv(csv, voxel_size)); });
    return 0;
  }
  const auto nul = std::find(rest.begin(), rest.end(), std::uint8_t{0});
  const auto split = static_cast<std::size_t>(nul - rest.begin());
  const auto positions = burrow::fuzz::scratch_file("positions.txt");
  const auto flags = burrow::fuzz::scratch_file("flags.txt");
  burrow::fuzz::write_file(positions, rest.first(split));
  burrow::fuzz::write_file(flags, rest.subspan(std::min(split + 1, rest.size())));
  const std::size_t max_frames = data[0] / 2 % 64;  // 0: every column
  burrow::fuzz::accept_user_errors([&] {
    make_project(burrow::io::read_removal_flags(positions, flags, voxel_size, max_frames));
  });
  return 0;
}
