// Raw voxels with a JSON sidecar (PATH.json) describing them.
//
// Sidecar: {"dims": [x, y, z], "type": "uint16", "endianness": "little",
//           "voxel_size_mm": [sx, sy, sz], "header_bytes": 0}

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "volume_backends.h"

namespace burrow::io::detail {

namespace {

namespace fs = std::filesystem;

fs::path sidecar_of(const fs::path& raw) {
  return fs::path(raw.string() + ".json");
}

void swap_bytes(std::span<std::byte> data, std::size_t width) {
  if (width == 1)
    return;
  for (std::size_t i = 0; i + width <= data.size(); i += width) {
    std::reverse(data.begin() + static_cast<std::ptrdiff_t>(i),
                 data.begin() + static_cast<std::ptrdiff_t>(i + width));
  }
}

// A count in the sidecar: JSON has one number type, and a fractional or out-of-range value
// must not become whatever a conversion to int64 makes of it.
std::int64_t whole_number(const nlohmann::json& value, const fs::path& sidecar, const char* key) {
  if (value.is_number_integer() &&
      (!value.is_number_unsigned() ||
       value.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT64_MAX))) {
    return value.get<std::int64_t>();
  }
  throw FileError("'" + sidecar.string() + "': \"" + key + "\" holds " + value.dump() +
                  "; expected a whole number");
}

class RawReader : public VolumeReader {
 public:
  explicit RawReader(const fs::path& path) : path_(path) {
    const fs::path sidecar = sidecar_of(path);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text_file(sidecar));
    } catch (const nlohmann::json::exception& e) {
      throw FileError("'" + sidecar.string() + "': not valid JSON: " + e.what());
    }
    auto need = [&](const char* key) -> const nlohmann::json& {
      if (!j.contains(key)) {
        throw FileError("'" + sidecar.string() + "': key \"" + key + "\" is missing");
      }
      return j.at(key);
    };
    try {
      const nlohmann::json& dims = need("dims");
      if (!dims.is_array() || dims.size() != 3)
        throw FileError("'" + sidecar.string() + "': \"dims\" must have 3 values");
      for (std::size_t axis = 0; axis < 3; ++axis)
        info_.dims[axis] = whole_number(dims[axis], sidecar, "dims");
      info_.type = voxel_type_from_name(need("type").get<std::string>());
      const std::string endian = j.value("endianness", "little");
      if (endian != "little" && endian != "big") {
        throw FileError("'" + sidecar.string() + "': endianness '" + endian +
                        "', expected little or big");
      }
      swap_ = endian == "big";
      header_ =
          j.contains("header_bytes") ? whole_number(j["header_bytes"], sidecar, "header_bytes") : 0;
      if (header_ < 0 || header_ > (std::int64_t{1} << 40))
        throw FileError("'" + sidecar.string() + "': \"header_bytes\" is " +
                        std::to_string(header_) +
                        "; expected the bytes before the voxels, from 0 to 2^40");
      if (j.contains("voxel_size_mm")) {
        const auto s = j.at("voxel_size_mm").get<std::vector<double>>();
        if (s.size() != 3)
          throw FileError("'" + sidecar.string() + "': \"voxel_size_mm\" must have 3 values");
        info_.spacing = Vec3{s[0] * 1e-3, s[1] * 1e-3, s[2] * 1e-3};
        info_.spacing_source = "sidecar";
      }
      if (j.contains("origin_mm")) {
        const auto origin = j.at("origin_mm").get<std::vector<double>>();
        if (origin.size() != 3)
          throw FileError("'" + sidecar.string() + "': \"origin_mm\" must have 3 values");
        info_.origin = {origin[0] * 1e-3, origin[1] * 1e-3, origin[2] * 1e-3};
      }
    } catch (const nlohmann::json::exception& e) {
      throw FileError("'" + sidecar.string() + "': " + e.what());
    } catch (const ParameterError& e) {
      throw FileError("'" + sidecar.string() + "': " + e.what());
    }
    info_.path = path;
    info_.format = VolumeFormat::raw;
    const std::uint64_t bytes = checked_volume_bytes(path, info_.dims, info_.type);
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec)
      throw FileError("'" + path.string() + "': cannot be read: " + ec.message());
    if (size != bytes + static_cast<std::uint64_t>(header_)) {
      throw FileError("'" + path.string() + "': has " + std::to_string(size) + " bytes, expected " +
                      std::to_string(bytes + static_cast<std::uint64_t>(header_)) + " for " +
                      std::to_string(info_.dims[0]) + "×" + std::to_string(info_.dims[1]) + "×" +
                      std::to_string(info_.dims[2]) + " " + voxel_type_name(info_.type) +
                      (size < bytes ? " (truncated?)" : ""));
    }
    in_.open(path, std::ios::binary);
    if (!in_)
      throw FileError("'" + path.string() + "': cannot be opened");
  }

  void read_slice(std::int64_t z, std::span<std::byte> out) override {
    const auto offset = header_ + z * static_cast<std::int64_t>(info_.slice_bytes());
    in_.seekg(offset);
    in_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
    if (!in_)
      throw FileError("'" + path_.string() + "': cannot read slice " + std::to_string(z));
    if (swap_)
      swap_bytes(out, voxel_bytes(info_.type));
  }

 private:
  fs::path path_;
  std::ifstream in_;
  std::int64_t header_ = 0;
  bool swap_ = false;
};

class RawWriter : public VolumeWriter {
 public:
  RawWriter(const fs::path& path, const VolumeInfo& g)
      : data_(path), sidecar_(sidecar_of(path)), geometry_(g) {
    out_.open(data_.temporary(), std::ios::binary | std::ios::trunc);
    if (!out_)
      throw FileError("'" + path.string() + "': cannot be created");
  }
  void write_slice(std::span<const std::byte> slice) override {
    out_.write(reinterpret_cast<const char*>(slice.data()),
               static_cast<std::streamsize>(slice.size()));
    if (!out_)
      throw FileError("'" + data_.target().string() + "': cannot write (disk full?)");
    ++z_;
  }
  void finish() override {
    if (z_ != geometry_.dims[2]) {
      throw FileError("'" + data_.target().string() + "': " + std::to_string(z_) +
                      " slices written, " + std::to_string(geometry_.dims[2]) + " expected");
    }
    out_.close();
    if (!out_)
      throw FileError("'" + data_.target().string() + "': cannot write (disk full?)");
    nlohmann::json j{
        {"dims", {geometry_.dims[0], geometry_.dims[1], geometry_.dims[2]}},
        {"type", voxel_type_name(geometry_.type)},
        {"endianness", "little"},
        {"header_bytes", 0},
        {"voxel_size_mm",
         {(*geometry_.spacing)[0] * 1e3, (*geometry_.spacing)[1] * 1e3,
          (*geometry_.spacing)[2] * 1e3}},
        {"origin_mm",
         {geometry_.origin[0] * 1e3, geometry_.origin[1] * 1e3, geometry_.origin[2] * 1e3}}};
    // Data first: a raw file without its sidecar is refused, so a crash between the two
    // renames leaves nothing that reads as complete.
    data_.commit();
    write_file_atomically(sidecar_, j.dump(2) + "\n");
  }

 private:
  AtomicReplacement data_;
  fs::path sidecar_;
  VolumeInfo geometry_;
  std::ofstream out_;
  std::int64_t z_ = 0;
};

}  // namespace

std::unique_ptr<VolumeReader> open_raw(const fs::path& path) {
  return std::make_unique<RawReader>(path);
}
std::unique_ptr<VolumeWriter> create_raw(const fs::path& path, const VolumeInfo& g) {
  return std::make_unique<RawWriter>(path, g);
}

}  // namespace burrow::io::detail
