// The raw reader and its JSON sidecar. An input is the sidecar's length (two bytes,
// little-endian), the sidecar, then the voxels.

#include "burrow/io/volume_io.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2)
    return 0;
  const std::size_t sidecar_bytes = std::min<std::size_t>(data[0] | (data[1] << 8), size - 2);
  const std::span<const std::uint8_t> sidecar{data + 2, sidecar_bytes};
  const std::span<const std::uint8_t> voxels{data + 2 + sidecar_bytes, size - 2 - sidecar_bytes};
  const auto path = burrow::fuzz::scratch_file("scan.raw");
  burrow::fuzz::write_file(path, voxels);
  burrow::fuzz::write_file(burrow::fuzz::scratch_file("scan.raw.json"), sidecar);
  burrow::fuzz::exercise_volume(path, {});
  return 0;
}
