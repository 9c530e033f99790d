#pragma once
// A thin RAII layer over HDF5's C API for the project file. Private to burrow_core so
// that no public header carries HDF5 types.

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "burrow/error.h"

namespace burrow::io::h5 {

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }
  /// Closes now and reports whether HDF5 succeeded (a write error can surface here).
  bool close() {
    const herr_t rc = id_ >= 0 ? closer_(id_) : 0;
    id_ = -1;
    return rc >= 0;
  }

 private:
  void reset() {
    if (id_ >= 0) {
      closer_(id_);
      id_ = -1;
    }
  }
  hid_t id_{-1};
  Closer closer_{nullptr};
};

/// Closes a file this process created to write (an atomic save's temporary). When a write
/// failed for want of space HDF5 cannot flush the file's metadata, and a close whose flush
/// fails leaves the file half closed for the rest of the process (HDF5 1.10). So the file
/// is flushed first; when that fails it is truncated (a temporary about to be removed: its
/// space comes back at once) before the close, and -1 is returned. Use it as the Handle's
/// closer of H5Fcreate's result.
herr_t close_created_file(hid_t file);

/// A 64-bit hash of `bytes` bytes (see hdf5_file.cpp): what the datasets' checksum
/// attributes and the project's seal (project_seal.h) hold.
[[nodiscard]] std::uint64_t checksum(const void* data, std::uint64_t bytes);

/// Silences HDF5's automatic error printing while alive; errors become exceptions.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t saved_function_{nullptr};
  void* saved_data_{nullptr};
};

/// The innermost messages of HDF5's current error stack, for exception texts.
[[nodiscard]] std::string error_stack_text();

/// Context for error messages: the file being read or written.
struct Context {
  std::string file;
  [[noreturn]] void fail(const std::string& what) const;
};

template <typename T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>) {
    return H5T_NATIVE_DOUBLE;
  } else if constexpr (std::is_same_v<T, float>) {
    return H5T_NATIVE_FLOAT;
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return H5T_NATIVE_INT32;
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return H5T_NATIVE_UINT32;
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return H5T_NATIVE_INT64;
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return H5T_NATIVE_UINT64;
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return H5T_NATIVE_UINT8;
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return H5T_NATIVE_UINT16;
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return H5T_NATIVE_INT16;
  } else {
    static_assert(!sizeof(T), "no HDF5 type for T");
  }
}

/// Element type and column count of a vector element: double → (double, 1),
/// std::array<double, 3> → (double, 3).
template <typename E>
struct Element {
  using scalar = E;
  static constexpr std::size_t columns = 1;
};
template <typename S, std::size_t N>
struct Element<std::array<S, N>> {
  using scalar = S;
  static constexpr std::size_t columns = N;
};

Handle create_group(const Context& ctx, hid_t parent, const std::string& name);
/// Opens a group; nullopt when absent.
std::optional<Handle> open_group(const Context& ctx, hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& name);

void write_raw(const Context& ctx, hid_t parent, const std::string& name, hid_t type,
               const void* data, std::uint64_t rows, std::size_t columns);
/// Reads a dataset of rank 1 (columns == 1) or rank 2 with `columns` columns; returns rows.
std::uint64_t read_shape(const Context& ctx, hid_t parent, const std::string& name,
                         std::size_t columns);
void read_raw(const Context& ctx, hid_t parent, const std::string& name, hid_t type, void* data);

template <typename E, typename A>
void write(const Context& ctx, hid_t parent, const std::string& name, const std::vector<E, A>& v) {
  using S = typename Element<E>::scalar;
  write_raw(ctx, parent, name, native_type<S>(), v.data(), v.size(), Element<E>::columns);
}

template <typename E, typename Vector = std::vector<E>>
Vector read(const Context& ctx, hid_t parent, const std::string& name) {
  using S = typename Element<E>::scalar;
  const std::uint64_t rows = read_shape(ctx, parent, name, Element<E>::columns);
  Vector v(rows);
  if (rows > 0) {
    read_raw(ctx, parent, name, native_type<S>(), v.data());
  }
  return v;
}

void write_attribute(const Context& ctx, hid_t object, const std::string& name,
                     const std::string& value);
void write_attribute(const Context& ctx, hid_t object, const std::string& name, std::int64_t value);
void write_attribute(const Context& ctx, hid_t object, const std::string& name, double value);
void write_attribute(const Context& ctx, hid_t object, const std::string& name,
                     const std::vector<double>& values);

bool has_attribute(hid_t object, const std::string& name);
std::string read_string_attribute(const Context& ctx, hid_t object, const std::string& name);
std::int64_t read_int_attribute(const Context& ctx, hid_t object, const std::string& name);
double read_double_attribute(const Context& ctx, hid_t object, const std::string& name);
std::vector<double> read_doubles_attribute(const Context& ctx, hid_t object,
                                           const std::string& name, std::size_t count);

/// Reads (`write` false) or writes one z slice of a 3D (z, y, x) dataset whose slices are
/// `nx` × `ny` elements of `memory_type`. Fails naming the slice.
void transfer_slice(const Context& ctx, hid_t dataset, hid_t memory_type, std::int64_t nx,
                    std::int64_t ny, std::int64_t z, void* data, bool write);

/// Names of the members of a group, in name order.
std::vector<std::string> member_names(const Context& ctx, hid_t group);

}  // namespace burrow::io::h5
