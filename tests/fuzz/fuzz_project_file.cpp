// The project loader and the summary `info` prints, on any bytes of a sealed file.
//
// Bytes without a seal go to HDF5 as they are (files written before seals), and HDF5
// 1.10.8 has memory faults on some damaged files that Burrow cannot fix: this harness
// found a heap overflow in HDF5's object-header code within 3,681 runs, before seals. So
// only inputs that begin with a seal are fuzzed: that the seal stops every change before
// HDF5 reads a byte is what is tested here. fuzz_project_values tests the loader's checks
// behind HDF5.

#include <cstring>

#include "burrow/io/project_file.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr char seal_magic[] = "BURROW-SEAL 1\n";
  if (size < sizeof seal_magic - 1 || std::memcmp(data, seal_magic, sizeof seal_magic - 1) != 0)
    return 0;
  const auto path = burrow::fuzz::scratch_file("experiment.burrow");
  burrow::fuzz::write_file(path, {data, size});
  burrow::fuzz::accept_user_errors([&] { (void)burrow::io::summarize_project(path); });
  burrow::fuzz::accept_user_errors([&] { (void)burrow::io::load_project(path); });
  return 0;
}
