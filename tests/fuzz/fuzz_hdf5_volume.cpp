// The HDF5 volume reader on well-formed HDF5 files of any shape, type and attributes.
//
// Raw bytes are not fed: HDF5 1.10.8 itself has memory faults on damaged files (a raw-byte
// version of this harness hit a heap overflow in HDF5's attribute code, H5O__attr_exists,
// within a minute), which Burrow cannot fix and no seal can stop in a scan another program
// wrote. So each input describes a file that HDF5 writes — rank, voxel type, dims up to
// 65,535 a side (declared, not written, when large), chunking, the dataset's name, the
// voxel-size and origin attributes with any values, counts and types — and the reader's
// own checks are what is fuzzed.
//
// Layout: rank, type, flags, 3 × u16 dims (z, y, x), 3 × f64 voxel size, 3 × f64 origin,
// voxels. Flags: 1 two attribute values, 2 int32 attributes, 4 voxel size, 8 origin,
// 0x10 chunked, 0x20 the dataset named "data", 0x80 dims up to 65,535 (else up to 16).

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

#include "burrow/io/volume_io.h"
#include "fuzz_support.h"

namespace {

constexpr std::size_t header_bytes = 3 + 6 + 24 + 24;
constexpr hsize_t largest_written_elements = 4096;

hid_t file_type(std::uint8_t selector) {
  const std::array<hid_t, 8> types{H5T_NATIVE_UINT8, H5T_NATIVE_UINT16, H5T_NATIVE_UINT32,
                                   H5T_NATIVE_FLOAT, H5T_NATIVE_INT16,  H5T_NATIVE_DOUBLE,
                                   H5T_NATIVE_INT8,  H5T_STD_U16BE};
  return types[selector % types.size()];
}

void write_attribute(hid_t set, const char* name, const std::uint8_t* bytes, std::uint8_t flags) {
  std::array<double, 3> values{};
  std::memcpy(values.data(), bytes, sizeof values);
  const hsize_t count = flags & 1 ? 2 : 3;
  const hid_t type = flags & 2 ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
  std::array<std::int32_t, 3> whole{};
  for (std::size_t i = 0; i < 3; ++i)
    whole[i] =
        static_cast<std::int32_t>(std::clamp(values[i] == values[i] ? values[i] : 0.0, -1e9, 1e9));
  const hid_t space = H5Screate_simple(1, &count, nullptr);
  const hid_t attribute = H5Acreate2(set, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attribute, type, flags & 2 ? static_cast<const void*>(whole.data()) : values.data());
  H5Aclose(attribute);
  H5Sclose(space);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < header_bytes)
    return 0;
  const int rank = 1 + data[0] % 4;  // 3 mostly matters, the others must be refused
  const hid_t type = file_type(data[1]);
  const std::uint8_t flags = data[2];
  std::array<hsize_t, 4> dims{0, 0, 0, 2};  // a fourth axis for rank 4
  for (std::size_t i = 0; i < 3; ++i)
    dims[i] = data[3 + 2 * i] | (data[4 + 2 * i] << 8);
  if (!(flags & 0x80))  // mostly small volumes, whose voxels are written and read
    for (auto& d : dims)
      d %= 17;
  const auto path = burrow::fuzz::scratch_file("scan.h5");
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Screate_simple(rank, dims.data(), nullptr);
  const hid_t creation = H5Pcreate(H5P_DATASET_CREATE);
  hsize_t elements = 1;
  for (int i = 0; i < rank; ++i)
    elements *= dims[static_cast<std::size_t>(i)];
  if (flags & 0x10 && elements > 0) {
    std::array<hsize_t, 4> chunk{};
    for (std::size_t i = 0; i < chunk.size(); ++i)
      chunk[i] = std::max<hsize_t>(1, std::min<hsize_t>(dims[i], 8));
    H5Pset_chunk(creation, rank, chunk.data());
  }
  const char* name = flags & 0x20 ? "data" : "volume";
  const hid_t set = H5Dcreate2(file, name, type, space, H5P_DEFAULT, creation, H5P_DEFAULT);
  if (set >= 0) {
    if (elements <= largest_written_elements && elements > 0) {
      std::vector<std::uint8_t> voxels(elements * H5Tget_size(type));
      const std::size_t given = size - header_bytes;
      for (std::size_t i = 0; i < voxels.size(); ++i)
        voxels[i] = given ? data[header_bytes + i % given] : 0;
      H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, voxels.data());
    }
    if (flags & 0x04)
      write_attribute(set, "voxel_size_mm", data + 9, flags & 3);
    if (flags & 0x08)
      write_attribute(set, "origin_mm", data + 33, flags & 3);
    H5Dclose(set);
  }
  H5Pclose(creation);
  H5Sclose(space);
  H5Fclose(file);
  burrow::fuzz::exercise_volume(path, {});
  burrow::fuzz::exercise_volume(path, {.voxel_size_mm = 0.07});
  return 0;
}
