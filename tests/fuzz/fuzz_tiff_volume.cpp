// The TIFF stack reader (classic and BigTIFF, ImageJ and OME descriptions) on any bytes.

#include "burrow/io/volume_io.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = burrow::fuzz::scratch_file("scan.tif");
  burrow::fuzz::write_file(path, {data, size});
  // Once with the metadata's voxel size (or its absence), once with the user's.
  burrow::fuzz::exercise_volume(path, {});
  burrow::fuzz::exercise_volume(path, {.voxel_size_mm = 0.07});
  return 0;
}
