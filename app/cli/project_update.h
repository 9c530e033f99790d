#pragma once
// A command's write of a project, safe against other writers: the project's lock
// (io::ProjectLock) is held from before the project is read until it is written, so a
// second Burrow writer is refused at once instead of losing the first one's work; and a
// project that changed on disk meanwhile (a program that does not lock) is not replaced:
// the result goes beside it.

#include <filesystem>
#include <string>

#include "burrow/io/file_guard.h"
#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::cli {

class ProjectUpdate {
 public:
  /// Locks `out`, the project the command will write, for `command` ("simulate"). Throws
  /// FileError naming the project and the process that holds its lock when another does.
  ProjectUpdate(std::string command, std::filesystem::path out);

  /// Saves `project` atomically to `out`. When `out` changed on disk since the lock was
  /// taken, it is left alone: the project is saved beside it (`NAME.COMMAND-PID.burrow`)
  /// and FileError names both.
  void save(const Project& project, Progress progress = {}) const;

  [[nodiscard]] const std::filesystem::path& path() const { return out_; }

 private:
  std::string command_;
  std::filesystem::path out_;
  io::ProjectLock lock_;
  io::FileStamp stamp_;  ///< of `out_` when locked
};

}  // namespace burrow::cli
