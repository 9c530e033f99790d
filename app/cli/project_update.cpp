#include "project_update.h"

#include <unistd.h>

#include "burrow/error.h"
#include "burrow/io/project_file.h"

namespace burrow::cli {

ProjectUpdate::ProjectUpdate(std::string command, std::filesystem::path out)
    : command_(std::move(command)),
      out_(std::move(out)),
      lock_(io::ProjectLock::acquire(out_, "burrow-cli " + command_)),
      stamp_(io::stamp_of(out_)) {}

void ProjectUpdate::save(const Project& project, Progress progress) const {
  if (io::stamp_of(out_) == stamp_) {
    io::save_project(project, out_, progress);
    return;
  }
  std::filesystem::path beside = out_;
  beside.replace_extension();
  beside += "." + command_ + "-" + std::to_string(::getpid()) + out_.extension().string();
  io::save_project(project, beside, progress);
  throw FileError("'" + out_.string() + "' changed on disk while " + command_ +
                  " ran (another program wrote it without taking its lock), so it was left "
                  "as it is; the result was saved as '" +
                  beside.string() + "': compare the two and keep the one you want");
}

}  // namespace burrow::cli
