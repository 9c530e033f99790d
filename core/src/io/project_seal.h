#pragma once
// The project file's seal: a checksum of the whole file, kept in the 512-byte user block
// HDF5 leaves free at the start of the file, and checked before HDF5 reads a byte.
//
// HDF5 1.10 trusts its own metadata: some damaged files make it read or write out of
// bounds (fuzz_project_file found heap overflows in its object-header code). The datasets'
// checksum attributes catch damaged values only after HDF5 has parsed the structure that
// holds them; the seal catches any change first. The block is text, so that
// `head -c 512 p.burrow` shows it:
//
//   BURROW-SEAL 1\nbytes 873012345\nhash 0123456789abcdef\n   (zero-padded to 512 bytes)
//
// `bytes` is the file's length, `hash` h5::checksum folded over its 1 MiB blocks after the
// user block. Files written before seals have a user block of zeros, or none, and are read
// as before.

#include <cstddef>
#include <filesystem>

namespace burrow::io::detail {

/// HDF5's smallest user block; the file's HDF5 data starts after it.
inline constexpr std::size_t seal_bytes = 512;

/// Writes the seal into a closed HDF5 file created with a user block of seal_bytes.
/// Throws FileError naming the file.
void write_seal(const std::filesystem::path& path);

/// Whether the file carries a seal; throws FileError naming the file when it does and the
/// file's length or content does not match it.
[[nodiscard]] bool check_seal(const std::filesystem::path& path);

}  // namespace burrow::io::detail
