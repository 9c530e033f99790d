#include "hdf5_file.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>

namespace burrow::io::h5 {

namespace {

constexpr const char* checksum_attribute = "checksum";
constexpr const char* checksum_bytes_attribute = "checksum_bytes";

// HDF5's own shutdown at exit closes the files left open, and crashes on one whose flush
// failed (a full disk). Every file Burrow writes is closed before it is used, so the
// shutdown has nothing to do: it is skipped. Set before HDF5 starts (this library's load).
[[maybe_unused]] const bool no_shutdown_at_exit = H5dont_atexit() >= 0;

}  // namespace

/// A 64-bit hash of `bytes` bytes in the style of xxHash64: four independent lanes of
/// multiply–rotate over 8-byte words (memory speed, several GB/s), then a mix. Detects any
/// change of the bytes but a 2⁻⁶⁴ chance; not a cryptographic hash.
std::uint64_t checksum(const void* data, std::uint64_t bytes) {
  constexpr std::uint64_t p1 = 0x9E3779B185EBCA87ull, p2 = 0xC2B2AE3D27D4EB4Full;
  const auto* b = static_cast<const unsigned char*>(data);
  std::uint64_t lane[4] = {p1 + p2, p2, 0, 0 - p1};
  std::uint64_t i = 0;
  for (; i + 32 <= bytes; i += 32)
    for (int k = 0; k < 4; ++k) {
      std::uint64_t word = 0;
      std::memcpy(&word, b + i + 8 * k, 8);
      lane[k] = std::rotl(lane[k] + word * p2, 31) * p1;
    }
  std::uint64_t h = std::rotl(lane[0], 1) + std::rotl(lane[1], 7) + std::rotl(lane[2], 12) +
                    std::rotl(lane[3], 18) + bytes;
  for (; i < bytes; ++i)
    h = (h ^ b[i]) * p1;
  h ^= h >> 33;
  h *= p2;
  h ^= h >> 29;
  h *= p1;
  return h ^ (h >> 32);
}

herr_t close_created_file(hid_t file) {
  // A close whose flush fails leaves the file half taken down, and a second close crashes;
  // so flush first, and when that fails, truncate the file before closing it.
  if (H5Fflush(file, H5F_SCOPE_LOCAL) >= 0)
    return H5Fclose(file);
  if (const ssize_t length = H5Fget_name(file, nullptr, 0); length > 0) {
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    if (H5Fget_name(file, name.data(), name.size()) >= 0) {
      name.resize(static_cast<std::size_t>(length));
      (void)::truncate(name.c_str(), 0);
    }
  }
  // HDF5 1.10 cannot close a file whose flush failed ("slist already enabled"): the
  // file stays open, its space freed, until the process ends; H5dont_atexit (above)
  // keeps HDF5's shutdown from crashing on it.
  (void)H5Fclose(file);
  return -1;  // the write failed all the same
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &saved_function_, &saved_data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::~QuietErrors() {
  H5Eset_auto2(H5E_DEFAULT, saved_function_, saved_data_);
}

namespace {

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* error, void* client) {
  auto* messages = static_cast<std::vector<std::string>*>(client);
  if (error->desc != nullptr && error->desc[0] != '\0') {
    messages->emplace_back(error->desc);
  }
  return 0;
}

}  // namespace

std::string error_stack_text() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &messages);
  H5Eclear2(H5E_DEFAULT);
  // The deepest entries say what actually went wrong ("truncated file", "No space left").
  std::string text;
  const std::size_t keep = std::min<std::size_t>(messages.size(), 2);
  for (std::size_t i = messages.size() - keep; i < messages.size(); ++i) {
    text += (text.empty() ? "" : "; ") + messages[i];
  }
  return text;
}

void Context::fail(const std::string& what) const {
  const std::string hdf5 = error_stack_text();
  // A full disk surfaces as a driver error whose text holds the whole write request.
  if (hdf5.find("errno = 28,") != std::string::npos)
    throw FileError("'" + file + "': " + what +
                    ": the disk is full (no space left on the device); nothing was written, "
                    "the file is as it was; free some space, or write elsewhere");
  if (hdf5.find("errno = 27,") != std::string::npos)
    throw FileError("'" + file + "': " + what +
                    ": the file would pass this process's size limit (ulimit -f); nothing was "
                    "written, the file is as it was");
  throw FileError("'" + file + "': " + what + (hdf5.empty() ? "" : " (HDF5: " + hdf5 + ")"));
}

bool exists(hid_t parent, const std::string& name) {
  return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0;
}

Handle create_group(const Context& ctx, hid_t parent, const std::string& name) {
  Handle g(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) {
    ctx.fail("cannot create group '" + name + "'");
  }
  return g;
}

std::optional<Handle> open_group(const Context& ctx, hid_t parent, const std::string& name) {
  if (!exists(parent, name)) {
    return std::nullopt;
  }
  Handle g(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) {
    ctx.fail("cannot open group '" + name + "'");
  }
  return g;
}

void write_raw(const Context& ctx, hid_t parent, const std::string& name, hid_t type,
               const void* data, std::uint64_t rows, std::size_t columns) {
  const std::array<hsize_t, 2> dims{rows, columns};
  Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims.data(), nullptr), H5Sclose);
  Handle set(
      H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!set.valid()) {
    ctx.fail("cannot create dataset '" + name + "'");
  }
  if (rows > 0 && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    ctx.fail("cannot write dataset '" + name + "'");
  }
  // Every dataset carries a checksum of its values, verified when it is read: a file damaged
  // after it was written (a disk, a copy, a stray write into it) is refused, not read as
  // numbers. Computed here at memory speed; HDF5's Fletcher-32 filter needs chunks, which
  // made saving 4× and loading 3× slower at the paper's scale.
  const std::uint64_t bytes = rows * columns * H5Tget_size(type);
  write_attribute(ctx, set.get(), checksum_attribute,
                  static_cast<std::int64_t>(checksum(data, bytes)));
  write_attribute(ctx, set.get(), checksum_bytes_attribute, static_cast<std::int64_t>(bytes));
  if (!set.close()) {
    ctx.fail("cannot write dataset '" + name + "'");
  }
}

std::uint64_t read_shape(const Context& ctx, hid_t parent, const std::string& name,
                         std::size_t columns) {
  if (!exists(parent, name)) {
    ctx.fail("dataset '" + name + "' is missing");
  }
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) {
    ctx.fail("cannot open dataset '" + name + "'");
  }
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::array<hsize_t, 2> dims{0, 0};
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) {
    ctx.fail("dataset '" + name + "' has rank " + std::to_string(rank) + ", expected " +
             (columns == 1 ? "1" : "2"));
  }
  const std::size_t found_columns = rank == 1 ? 1 : dims[1];
  if ((columns == 1 && rank != 1) || (columns > 1 && (rank != 2 || found_columns != columns))) {
    ctx.fail("dataset '" + name + "' has " + std::to_string(found_columns) + " columns, expected " +
             std::to_string(columns));
  }
  return dims[0];
}

void read_raw(const Context& ctx, hid_t parent, const std::string& name, hid_t type, void* data) {
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid() || H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    ctx.fail("cannot read dataset '" + name + "' (file truncated or damaged?)");
  }
  // Files before 2026-12-25 carry none; a dataset read as another type than it was
  // written (the same bytes are not compared) is not checked either.
  if (!has_attribute(set.get(), checksum_attribute))
    return;
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const auto points = H5Sget_simple_extent_npoints(space.get());
  const std::uint64_t bytes =
      static_cast<std::uint64_t>(std::max<hssize_t>(0, points)) * H5Tget_size(type);
  if (static_cast<std::int64_t>(bytes) !=
      read_int_attribute(ctx, set.get(), checksum_bytes_attribute))
    return;
  if (static_cast<std::int64_t>(checksum(data, bytes)) !=
      read_int_attribute(ctx, set.get(), checksum_attribute))
    ctx.fail("dataset '" + name +
             "' does not match its checksum: the file was damaged after it was written (a "
             "disk, a copy, another program writing into it); expected the file as Burrow "
             "saved it");
}

namespace {

void write_attribute_raw(const Context& ctx, hid_t object, const std::string& name, hid_t type,
                         hid_t space, const void* data) {
  if (H5Aexists(object, name.c_str()) > 0) {
    H5Adelete(object, name.c_str());
  }
  Handle attribute(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute.get(), type, data) < 0) {
    ctx.fail("cannot write attribute '" + name + "'");
  }
}

Handle open_attribute(const Context& ctx, hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) {
    ctx.fail("attribute '" + name + "' is missing");
  }
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) {
    ctx.fail("cannot open attribute '" + name + "'");
  }
  return attribute;
}

Handle utf8_string_type() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

}  // namespace

void write_attribute(const Context& ctx, hid_t object, const std::string& name,
                     const std::string& value) {
  Handle type = utf8_string_type();
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* text = value.c_str();
  write_attribute_raw(ctx, object, name, type.get(), space.get(), &text);
}

void write_attribute(const Context& ctx, hid_t object, const std::string& name,
                     std::int64_t value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attribute_raw(ctx, object, name, H5T_NATIVE_INT64, space.get(), &value);
}

void write_attribute(const Context& ctx, hid_t object, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attribute_raw(ctx, object, name, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void write_attribute(const Context& ctx, hid_t object, const std::string& name,
                     const std::vector<double>& values) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  write_attribute_raw(ctx, object, name, H5T_NATIVE_DOUBLE, space.get(), values.data());
}

bool has_attribute(hid_t object, const std::string& name) {
  return H5Aexists(object, name.c_str()) > 0;
}

std::string read_string_attribute(const Context& ctx, hid_t object, const std::string& name) {
  Handle attribute = open_attribute(ctx, object, name);
  Handle stored(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_STRING) {
    ctx.fail("attribute '" + name + "' is not a string");
  }
  if (H5Tis_variable_str(stored.get()) > 0) {
    Handle type = utf8_string_type();
    char* text = nullptr;
    if (H5Aread(attribute.get(), type.get(), &text) < 0) {
      ctx.fail("cannot read attribute '" + name + "'");
    }
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  // Fixed-length strings, as other tools may write them.
  const std::size_t size = H5Tget_size(stored.get());
  std::string value(size, '\0');
  if (H5Aread(attribute.get(), stored.get(), value.data()) < 0) {
    ctx.fail("cannot read attribute '" + name + "'");
  }
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

std::int64_t read_int_attribute(const Context& ctx, hid_t object, const std::string& name) {
  Handle attribute = open_attribute(ctx, object, name);
  Handle stored(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_INTEGER) {
    ctx.fail("attribute '" + name + "' is not an integer");
  }
  std::int64_t value = 0;
  if (H5Aread(attribute.get(), H5T_NATIVE_INT64, &value) < 0) {
    ctx.fail("cannot read attribute '" + name + "'");
  }
  return value;
}

double read_double_attribute(const Context& ctx, hid_t object, const std::string& name) {
  Handle attribute = open_attribute(ctx, object, name);
  double value = 0;
  if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0) {
    ctx.fail("cannot read attribute '" + name + "' as a number");
  }
  return value;
}

std::vector<double> read_doubles_attribute(const Context& ctx, hid_t object,
                                           const std::string& name, std::size_t count) {
  Handle attribute = open_attribute(ctx, object, name);
  Handle space(H5Aget_space(attribute.get()), H5Sclose);
  const auto n = H5Sget_simple_extent_npoints(space.get());
  if (n != static_cast<hssize_t>(count)) {
    ctx.fail("attribute '" + name + "' has " + std::to_string(n) + " values, expected " +
             std::to_string(count));
  }
  std::vector<double> values(count);
  if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, values.data()) < 0) {
    ctx.fail("cannot read attribute '" + name + "' as numbers");
  }
  return values;
}

void transfer_slice(const Context& ctx, hid_t dataset, hid_t memory_type, std::int64_t nx,
                    std::int64_t ny, std::int64_t z, void* data, bool write) {
  Handle file_space(H5Dget_space(dataset), H5Sclose);
  const hsize_t start[3] = {static_cast<hsize_t>(z), 0, 0};
  const hsize_t count[3] = {1, static_cast<hsize_t>(ny), static_cast<hsize_t>(nx)};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memory_space(H5Screate_simple(3, count, nullptr), H5Sclose);
  const herr_t rc =
      write
          ? H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data)
          : H5Dread(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data);
  if (rc < 0) {
    ctx.fail(write ? "cannot write slice " + std::to_string(z) + " (disk full?)"
                   : "cannot read slice " + std::to_string(z) + " (truncated or damaged?)");
  }
}

namespace {
herr_t collect_name(hid_t /*group*/, const char* name, const H5L_info_t* /*info*/, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> member_names(const Context& ctx, hid_t group) {
  std::vector<std::string> names;
  if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names) < 0) {
    ctx.fail("cannot list group members");
  }
  return names;
}

}  // namespace burrow::io::h5
