#pragma once
// What every harness shares. The readers take paths, so each input is written to a file
// of this process's own first; and a harness accepts exactly two outcomes — the reader
// succeeds, or it throws burrow::Error (a user error the CLI prints and exits 1 for).
// Anything else — another exception (the CLI's exit 2), a crash, a sanitizer report, an
// allocation beyond libFuzzer's -malloc_limit_mb — is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string_view>

#include "burrow/error.h"

namespace burrow::fuzz {

/// `name` inside a folder of this process's own (in /dev/shm where it exists, so that
/// millions of executions do not wear a disk), created on first use.
[[nodiscard]] std::filesystem::path scratch_file(std::string_view name);

/// Writes `bytes` to `path`, replacing it.
void write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

/// Runs `read`; a burrow::Error is an accepted answer to a bad input (printed when the
/// environment has BURROW_FUZZ_SAY, to see how far inputs get).
template <class Read>
void accept_user_errors(Read&& read) {
  try {
    read();
  } catch (const burrow::Error& e) {
    if (std::getenv("BURROW_FUZZ_SAY"))
      std::fprintf(stderr, "refused: %s\n", e.what());
  }
}

}  // namespace burrow::fuzz

#include "burrow/model/project.h"

namespace burrow::io {
struct ReadOptions;
}

namespace burrow::fuzz {

/// What a caller of the volume API does with a scan: probe it, open it, stream its slices
/// (the first and last 16 of a tall stack, which is where truncation shows), and read it
/// whole when it is small. Slices over 64 MiB are not read: a file may declare that much
/// legitimately, and the harness's buffer is not the reader's allocation under test.
void exercise_volume(const std::filesystem::path& path, const io::ReadOptions& options);

/// A small project with something in every group: a scan, grains, avatars, contacts, an
/// excavation, a tunnel and a simulation frame with a contact and a bond.
[[nodiscard]] Project small_project();

}  // namespace burrow::fuzz
