#include "burrow/io/png.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

namespace {

void put32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8)
    out.push_back(static_cast<char>((v >> s) & 0xFF));
}

void chunk(std::string& out, const char* type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  put32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                              static_cast<uInt>(body.size()))));
}

}  // namespace

void write_png(const std::filesystem::path& path, std::int64_t width, std::int64_t height,
               int channels, std::span<const std::uint8_t> pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) ||
      pixels.size() != static_cast<std::size_t>(width * height * channels)) {
    throw FileError("'" + path.string() + "': invalid image size for PNG");
  }
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(height * (width * channels + 1)));
  for (std::int64_t y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    const auto* row = pixels.data() + y * width * channels;
    raw.insert(raw.end(), row, row + width * channels);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, raw.data(),
                static_cast<uLong>(raw.size()), 6) != Z_OK) {
    throw FileError("'" + path.string() + "': cannot compress the image");
  }
  packed.resize(packed_size);
  std::string header;
  put32(header, static_cast<std::uint32_t>(width));
  put32(header, static_cast<std::uint32_t>(height));
  header += std::string{8, static_cast<char>(channels == 1 ? 0 : 2), 0, 0, 0};
  std::string out = "\x89PNG\r\n\x1a\n";
  chunk(out, "IHDR", header);
  chunk(out, "IDAT", packed);
  chunk(out, "IEND", "");
  write_file_atomically(path, out);
}

void write_slice_png(const Volume& v, SliceAxis axis, std::int64_t index, bool labels,
                     const std::filesystem::path& path) {
  const int a = static_cast<int>(axis);
  if (!v.in_memory() || index < 0 || index >= v.dims[a]) {
    const std::string volume = v.source_path.empty() ? "the volume" : "'" + v.source_path + "'";
    throw ParameterError(volume + ": slice " + std::to_string(index) + " along " + "xyz"[a] +
                         " is outside it; expected 0 to " + std::to_string(v.dims[a] - 1) +
                         " (nothing written to '" + path.string() + "')");
  }
  // Picture axes: (u, w) = (x, y) for z slices, (x, z) for y slices, (y, z) for x slices.
  const int u = axis == SliceAxis::x ? 1 : 0;
  const int w = axis == SliceAxis::z ? 1 : 2;
  const std::int64_t width = v.dims[u], height = v.dims[w];
  std::vector<double> values(static_cast<std::size_t>(width * height));
  for (std::int64_t r = 0; r < height; ++r) {
    for (std::int64_t c = 0; c < width; ++c) {
      std::int64_t ijk[3];
      ijk[a] = index, ijk[u] = c, ijk[w] = height - 1 - r;  // +w up
      values[static_cast<std::size_t>(r * width + c)] =
          v.value(static_cast<std::size_t>((ijk[2] * v.dims[1] + ijk[1]) * v.dims[0] + ijk[0]));
    }
  }
  if (labels) {
    std::vector<std::uint8_t> rgb(values.size() * 3);
    for (std::size_t p = 0; p < values.size(); ++p) {
      const auto label = static_cast<std::uint32_t>(values[p]);
      std::uint32_t h = label * 2654435761u;
      h ^= h >> 15;
      for (int ch = 0; ch < 3; ++ch) {
        rgb[p * 3 + static_cast<std::size_t>(ch)] =
            label == 0 ? 0 : static_cast<std::uint8_t>(70 + ((h >> (8 * ch)) & 0xFF) * 185 / 255);
      }
    }
    write_png(path, width, height, 3, rgb);
    return;
  }
  std::vector<double> sorted = values;
  const auto lo_it = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 200);
  std::nth_element(sorted.begin(), lo_it, sorted.end());
  const double lo = *lo_it;
  const auto hi_it =
      sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() - 1 - sorted.size() / 200);
  std::nth_element(sorted.begin(), hi_it, sorted.end());
  const double hi = std::max(*hi_it, lo + 1e-12);
  std::vector<std::uint8_t> grey(values.size());
  for (std::size_t p = 0; p < values.size(); ++p) {
    grey[p] =
        static_cast<std::uint8_t>(std::clamp((values[p] - lo) / (hi - lo) * 255.0, 0.0, 255.0));
  }
  write_png(path, width, height, 1, grey);
}

}  // namespace burrow::io
