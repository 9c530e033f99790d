#pragma once
// Minimal PNG output for pictures of slices (documentation, reports, quick looks).

#include <cstdint>
#include <filesystem>
#include <span>

#include "burrow/model/volume.h"

namespace burrow::io {

/// Writes 8-bit grey (channels 1) or RGB (channels 3) pixels, rows top to bottom, as a
/// PNG, atomically. Throws FileError.
void write_png(const std::filesystem::path& path, std::int64_t width, std::int64_t height,
               int channels, std::span<const std::uint8_t> pixels);

enum class SliceAxis : std::uint8_t { x, y, z };

/// A picture of one slice of a volume: grey values windowed between the 0.5th and 99.5th
/// percentiles (or, for `labels`, every label its own colour and 0 black). Rows are drawn
/// with +y (or +z) up. Throws FileError for an index outside the volume.
void write_slice_png(const Volume& volume, SliceAxis axis, std::int64_t index, bool labels,
                     const std::filesystem::path& path);

}  // namespace burrow::io
