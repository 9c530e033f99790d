#include "project_seal.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/error.h"
#include "hdf5_file.h"

namespace burrow::io::detail {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view seal_magic = "BURROW-SEAL 1\n";
constexpr std::size_t hash_block_bytes = std::size_t{1} << 20;

struct Seal {
  std::uint64_t bytes = 0;
  std::uint64_t hash = 0;
};

// The hash of everything after the user block; the fixed block size keeps it independent
// of how the file is read.
std::uint64_t content_hash(std::istream& in, const fs::path& path) {
  std::vector<char> block(hash_block_bytes);
  std::uint64_t folded = 0x27D4EB2F165667C5ull;
  in.seekg(static_cast<std::streamoff>(seal_bytes));
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const auto got = static_cast<std::uint64_t>(in.gcount());
    if (got == 0)
      break;
    folded = std::rotl(folded ^ h5::checksum(block.data(), got), 27) * 0x9E3779B185EBCA87ull;
  }
  if (in.bad())
    throw FileError("'" + path.string() + "': cannot be read to check its seal");
  return folded;
}

std::string hex(std::uint64_t value) {
  std::array<char, 16> text{};
  const auto [end, ec] = std::to_chars(text.data(), text.data() + text.size(), value, 16);
  const std::string digits(text.data(), end);
  return std::string(16 - digits.size(), '0') + digits;
}

// "KEY VALUE\n" at `at` in `block`; advances `at`. False when the line is not there.
bool read_field(std::string_view block, std::size_t& at, std::string_view key, int base,
                std::uint64_t& value) {
  if (block.substr(at, key.size()) != key || at + key.size() >= block.size() ||
      block[at + key.size()] != ' ')
    return false;
  const char* first = block.data() + at + key.size() + 1;
  const char* last = block.data() + block.size();
  const auto [end, ec] = std::from_chars(first, last, value, base);
  if (ec != std::errc{} || end == last || *end != '\n')
    return false;
  at = static_cast<std::size_t>(end - block.data()) + 1;
  return true;
}

}  // namespace

void write_seal(const fs::path& path) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  if (!file)
    throw FileError("'" + path.string() + "': cannot be opened to seal it");
  file.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::uint64_t>(file.tellg());
  const std::uint64_t hash = content_hash(file, path);
  file.clear();
  const std::string text =
      std::string(seal_magic) + "bytes " + std::to_string(bytes) + "\nhash " + hex(hash) + "\n";
  std::array<char, seal_bytes> block{};
  std::copy(text.begin(), text.end(), block.begin());
  file.seekp(0);
  file.write(block.data(), static_cast<std::streamsize>(block.size()));
  file.flush();
  if (!file)
    throw FileError("'" + path.string() + "': cannot write its seal (disk full?)");
}

bool check_seal(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, seal_bytes> block{};
  in.read(block.data(), static_cast<std::streamsize>(block.size()));
  const std::string_view view(block.data(), static_cast<std::size_t>(in.gcount()));
  if (!view.starts_with(seal_magic))
    return false;
  std::size_t at = seal_magic.size();
  Seal seal;
  if (!read_field(view, at, "bytes", 10, seal.bytes) ||
      !read_field(view, at, "hash", 16, seal.hash)) {
    throw FileError("'" + path.string() +
                    "': its seal (the first 512 bytes) is damaged: the file was changed "
                    "after Burrow saved it; restore a backup");
  }
  std::error_code ec;
  const std::uint64_t bytes = fs::file_size(path, ec);
  const std::string changed = "'" + path.string() + "': changed since Burrow saved it: ";
  const std::string what_to_do =
      ". Damaged on a disk or in a copy: restore a backup. Edited on purpose by another "
      "program (h5py): reseal it to accept the change";
  if (ec || bytes != seal.bytes) {
    throw FileError(changed + "it has " + std::to_string(bytes) + " bytes, but was saved with " +
                    std::to_string(seal.bytes) +
                    (bytes < seal.bytes ? " (truncated: an interrupted copy?)" : "") + what_to_do);
  }
  in.clear();
  if (content_hash(in, path) != seal.hash) {
    throw FileError(changed + "its content no longer matches its seal" + what_to_do);
  }
  return true;
}

}  // namespace burrow::io::detail
