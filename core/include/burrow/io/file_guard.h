#pragma once
// Guards for a user's files: which file a path names (so that an output is never an
// input), whether a file changed since it was read, and an advisory lock that every
// writer of a project holds (so that two writers never lose each other's work).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace burrow::io {

/// What identifies a file's content on disk at one moment: its device and inode, size and
/// modification time (ns). A file replaced by an atomic save gets a new inode.
struct FileStamp {
  bool exists = false;
  std::uint64_t device = 0, inode = 0, size = 0;
  std::int64_t modified_ns = 0;
  bool operator==(const FileStamp&) const = default;
};

/// The stamp of `path` now (`exists` false when there is nothing there). Follows links.
[[nodiscard]] FileStamp stamp_of(const std::filesystem::path& path);

/// Whether `a` and `b` name the same file: the same device and inode when both exist
/// (hard links and symbolic links included), the same absolute path with `.`, `..` and
/// links resolved when either does not exist yet.
[[nodiscard]] bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// An advisory lock (flock) on a project file, on a hidden `.NAME.lock` beside it (the
/// project itself is replaced by rename on every save, so it cannot carry the lock). Every
/// Burrow writer of a project holds it: a CLI command that updates a project from before
/// it reads it until it has written it, the app while it saves. The lock file stays
/// (removing it would let two writers lock two different files); it records who holds
/// it, for the message a second writer gets. Released by the destructor, and by the
/// system when the process dies.
class ProjectLock {
 public:
  /// Takes the lock of `project` for `holder` (e.g. "burrow-cli simulate"), without
  /// waiting. Throws FileError naming the project and the holder (its process id, command
  /// and since when) when another writer has it, or when the lock file cannot be made.
  [[nodiscard]] static ProjectLock acquire(const std::filesystem::path& project,
                                           std::string_view holder);
  /// As `acquire`, but returns nothing when another writer holds the lock, and says who
  /// in `held_by` (when given).
  [[nodiscard]] static std::optional<ProjectLock> try_acquire(const std::filesystem::path& project,
                                                              std::string_view holder,
                                                              std::string* held_by = nullptr);
  ProjectLock(ProjectLock&& other) noexcept;
  ProjectLock& operator=(ProjectLock&& other) noexcept;
  ProjectLock(const ProjectLock&) = delete;
  ProjectLock& operator=(const ProjectLock&) = delete;
  ~ProjectLock();

  /// The lock file of `project`.
  [[nodiscard]] static std::filesystem::path lock_path(const std::filesystem::path& project);

 private:
  explicit ProjectLock(int fd) : fd_(fd) {}
  void release() noexcept;
  int fd_ = -1;
};

/// Removes the temporaries that dead processes left beside `target` (`.NAME.tmp-PID-N`,
/// files or folders of an atomic write killed before it committed). A temporary whose
/// process still runs, or that was written to in the last ten minutes (a process of another
/// machine or container writing into a shared folder), is left alone.
void remove_stale_temporaries(const std::filesystem::path& target);

}  // namespace burrow::io
