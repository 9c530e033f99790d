// The project loader's own checks, behind HDF5's: every input edits the values and the
// lengths of a well-formed project's datasets through HDF5, as a script with h5py could,
// and the result must load or be refused with a FileError — whatever the edit, no crash,
// no exit 2. (fuzz_project_file feeds raw bytes, which the seal stops before HDF5.)
//
// An input is a sequence of 12-byte edits: kind, target (the file's datasets and numeric
// attributes in name order, modulo their count), element (16 bits, modulo the target's
// elements) and 8 bytes of value. Kind 0–5 overwrites the element with the value's first
// bytes; kind 6–7 keeps only the first (value modulo rows) rows of a dataset. An edited
// dataset loses its checksum attribute (files written before checksums have none), and the
// file its seal.

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "burrow/io/project_file.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;

constexpr std::size_t edit_bytes = 12;
constexpr std::size_t seal_bytes = 512;

const std::string& template_project() {
  static const std::string bytes = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // an edit of a deleted target fails quietly
    const fs::path path = burrow::fuzz::scratch_file("template.burrow");
    burrow::io::save_project(burrow::fuzz::small_project(), path);
    // Unedited, it must load, or every input would stop at the same refusal.
    (void)burrow::io::load_project(path);
    std::ifstream in(path, std::ios::binary);
    std::string all{std::istreambuf_iterator<char>(in), {}};
    std::fill_n(all.begin(), seal_bytes, '\0');  // as written before seals: edits keep it valid
    return all;
  }();
  return bytes;
}

// What an edit can change: a dataset ("grains/centroid_m") or a numeric attribute
// ("scans/0000@voxel_size_m").
struct Target {
  std::string object;
  std::string attribute;  // empty for a dataset
};

herr_t collect_attribute(hid_t object, const char* name, const H5A_info_t*, void* context) {
  auto& [targets, path] = *static_cast<std::pair<std::vector<Target>*, std::string>*>(context);
  const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  const H5T_class_t kind = H5Tget_class(type);
  if (kind == H5T_INTEGER || kind == H5T_FLOAT)
    targets->push_back({path, name});
  H5Tclose(type);
  H5Aclose(attribute);
  return 0;
}

herr_t collect_target(hid_t file, const char* name, const H5O_info_t* info, void* targets) {
  auto* list = static_cast<std::vector<Target>*>(targets);
  if (info->type == H5O_TYPE_DATASET)
    list->push_back({name, {}});
  const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
  std::pair<std::vector<Target>*, std::string> context{list, name};
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &context);
  H5Oclose(object);
  return 0;
}

void edit_attribute(hid_t file, const Target& target, const std::uint8_t* record) {
  const hid_t attribute = H5Aopen_by_name(file, target.object.c_str(), target.attribute.c_str(),
                                          H5P_DEFAULT, H5P_DEFAULT);
  const hid_t file_type = H5Aget_type(attribute);
  const hid_t type = H5Tget_native_type(file_type, H5T_DIR_ASCEND);
  const hid_t space = H5Aget_space(attribute);
  const auto elements =
      static_cast<std::size_t>(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(space)));
  const std::size_t width = H5Tget_size(type);
  std::vector<std::uint8_t> values(elements * width);
  if (elements > 0 && H5Aread(attribute, type, values.data()) >= 0) {
    const std::size_t element = (record[2] | (record[3] << 8)) % elements;
    std::memcpy(values.data() + element * width, record + 4, std::min<std::size_t>(width, 8));
    H5Awrite(attribute, type, values.data());
  }
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(file_type);
  H5Aclose(attribute);
}

void edit(hid_t file, const std::string& name, const std::uint8_t* record) {
  const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  const hid_t file_type = H5Dget_type(set);
  const hid_t type = H5Tget_native_type(file_type, H5T_DIR_ASCEND);
  const hid_t space = H5Dget_space(set);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  const std::size_t width = H5Tget_size(type);
  const std::size_t elements = static_cast<std::size_t>(dims[0] * (rank == 2 ? dims[1] : 1));
  std::vector<std::uint8_t> values(elements * width);
  const bool readable =
      H5Tget_class(type) != H5T_STRING && rank >= 1 && rank <= 2 &&
      (elements == 0 || H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
  const std::uint8_t kind = record[0] % 8;
  if (readable && kind < 6 && elements > 0) {
    const std::size_t element = (record[2] | (record[3] << 8)) % elements;
    std::memcpy(values.data() + element * width, record + 4, std::min<std::size_t>(width, 8));
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  }
  if (H5Aexists(set, "checksum") > 0)
    H5Adelete(set, "checksum");
  H5Sclose(space);
  H5Dclose(set);
  if (readable && kind >= 6 && dims[0] > 0) {
    std::uint64_t keep = 0;
    std::memcpy(&keep, record + 4, 8);
    hsize_t shorter[2] = {keep % dims[0], dims[1]};
    H5Ldelete(file, name.c_str(), H5P_DEFAULT);
    const hid_t new_space = H5Screate_simple(rank, shorter, nullptr);
    const hid_t shorter_set =
        H5Dcreate2(file, name.c_str(), file_type, new_space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (shorter[0] > 0)
      H5Dwrite(shorter_set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Dclose(shorter_set);
    H5Sclose(new_space);
  }
  H5Tclose(type);
  H5Tclose(file_type);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& original = template_project();
  const fs::path path = burrow::fuzz::scratch_file("edited.burrow");
  burrow::fuzz::write_file(
      path, {reinterpret_cast<const std::uint8_t*>(original.data()), original.size()});
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0)
    std::abort();               // the template itself is broken
  std::vector<Target> targets;  // in the order H5Ovisit gives: names, depth first
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, collect_target, &targets, H5O_INFO_BASIC);
  for (std::size_t at = 0; at + edit_bytes <= size && !targets.empty(); at += edit_bytes) {
    const Target& target = targets[data[at + 1] % targets.size()];
    if (target.attribute.empty())
      edit(file, target.object, data + at);
    else
      edit_attribute(file, target, data + at);
  }
  H5Fclose(file);
  burrow::fuzz::accept_user_errors([&] { (void)burrow::io::load_project(path); });
  return 0;
}
