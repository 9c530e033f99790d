#pragma once
// Writing files so that readers see either the old file or the complete new one.

#include <cstdint>
#include <filesystem>
#include <string_view>

namespace burrow::io {

/// A temporary path beside `target` that becomes `target` on commit().
///
/// Write the file at `temporary()`, then call `commit()`: it flushes the file to disk and
/// renames it over the target. If commit() is not reached (an exception, a full disk), the
/// destructor deletes the temporary file and the target is untouched.
class AtomicReplacement {
 public:
  explicit AtomicReplacement(std::filesystem::path target);
  ~AtomicReplacement();
  AtomicReplacement(const AtomicReplacement&) = delete;
  AtomicReplacement& operator=(const AtomicReplacement&) = delete;

  [[nodiscard]] const std::filesystem::path& temporary() const { return temporary_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// fsyncs the temporary file, renames it over the target and fsyncs the directory.
  /// Throws FileError naming the target on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_{false};
};

/// A folder written whole or not at all. The writer fills `temporary()`, a hidden
/// `.NAME.tmp-PID-N` beside the target; `commit` flushes every file in it and puts it in
/// the target's place: one rename when there is no target, else the old folder is renamed
/// aside (`.NAME.old-PID-N`), the new one into place and the old one removed (a process
/// killed between the two renames leaves the old folder aside; remove_stale_temporaries
/// puts it back). Destroyed without a commit, the temporary is removed, and the target is
/// as it was. Temporaries of dead processes beside the target are removed first.
class AtomicFolder {
 public:
  explicit AtomicFolder(std::filesystem::path target);
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  [[nodiscard]] const std::filesystem::path& temporary() const { return temporary_; }
  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  /// Throws FileError naming the target on failure; the target is then as it was.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_{false};
};

/// Writes `content` to `path` atomically. Throws FileError naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Reads a whole text file of at most `largest_bytes`. Throws FileError naming the path
/// when it cannot be read, is not a regular file (a folder, a device such as /dev/zero, a
/// pipe) or is larger.
[[nodiscard]] std::string read_text_file(const std::filesystem::path& path,
                                         std::uintmax_t largest_bytes = std::uintmax_t{64} << 20);

}  // namespace burrow::io
