#pragma once
// Raw binary streams of trivially copyable values and vectors, for checkpoints: a vector
// is its u64 length and its bytes. Little-endian machines only (checked at compile time).

#include <bit>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "burrow/error.h"

namespace burrow::dem::detail {

static_assert(std::endian::native == std::endian::little, "checkpoints are little-endian");

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <typename T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value(static_cast<std::uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()),
               static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void text(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  explicit Reader(std::istream& in) : in_(in) {}
  template <typename T>
  T value() {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_)
      throw FileError("checkpoint: truncated; expected a complete checkpoint");
    return v;
  }
  template <typename T>
  std::vector<T> vector(std::uint64_t max_size) {
    const auto n = value<std::uint64_t>();
    if (n > max_size)
      throw FileError("checkpoint: a list of " + std::to_string(n) + " entries; expected at most " +
                      std::to_string(max_size) + " (not a checkpoint of this model, or corrupt)");
    std::vector<T> v(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in_)
      throw FileError("checkpoint: truncated; expected a complete checkpoint");
    return v;
  }
  std::string text(std::uint64_t max_size) {
    const std::vector<char> chars = vector<char>(max_size);
    return {chars.begin(), chars.end()};
  }

 private:
  std::istream& in_;
};

}  // namespace burrow::dem::detail
