#include "burrow/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "burrow/error.h"
#include "burrow/io/file_guard.h"

namespace burrow::io {

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

void fsync_path(const std::filesystem::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    throw FileError("cannot open '" + path.string() + "' to flush it: " + errno_text());
  }
  const int rc = ::fsync(fd);
  const std::string error = rc != 0 ? errno_text() : std::string();
  ::close(fd);
  if (rc != 0 && !directory) {
    throw FileError("cannot flush '" + path.string() + "' to disk: " + error);
  }
}

/// `.NAME.KIND-PID-N` beside `target`: unique per process and per object, in the target's
/// directory so that rename is atomic, and named so that remove_stale_temporaries finds it.
std::filesystem::path sibling(const std::filesystem::path& target, const char* kind) {
  static std::atomic<unsigned> counter{0};
  const auto directory = target.has_parent_path() ? target.parent_path() : ".";
  return directory / ("." + target.filename().string() + "." + kind + "-" +
                      std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

void fsync_tree(const std::filesystem::path& folder) {
  std::error_code ec;
  for (std::filesystem::recursive_directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->is_regular_file(ec))
      fsync_path(it->path(), false);
    else if (it->is_directory(ec))
      fsync_path(it->path(), true);
  }
  if (ec)
    throw FileError("cannot read back '" + folder.string() + "': " + ec.message());
  fsync_path(folder, true);
}

}  // namespace

AtomicReplacement::AtomicReplacement(std::filesystem::path target)
    : target_(std::move(target)), temporary_(sibling(target_, "tmp")) {}

AtomicReplacement::~AtomicReplacement() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

void AtomicReplacement::commit() {
  fsync_path(temporary_, false);
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    throw FileError("cannot replace '" + target_.string() + "': " + errno_text());
  }
  committed_ = true;
  fsync_path(target_.has_parent_path() ? target_.parent_path() : ".", true);
}

AtomicFolder::AtomicFolder(std::filesystem::path target)
    : target_(std::move(target)), temporary_(sibling(target_, "tmp")) {
  remove_stale_temporaries(target_);
  std::error_code ec;
  std::filesystem::create_directories(temporary_, ec);
  if (ec)
    throw FileError("'" + target_.string() + "': cannot create the folder '" + temporary_.string() +
                    "' to write it in: " + ec.message());
}

AtomicFolder::~AtomicFolder() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove_all(temporary_, ignored);
  }
}

void AtomicFolder::commit() {
  fsync_tree(temporary_);
  std::error_code ec;
  const bool replacing = std::filesystem::exists(target_, ec);
  const std::filesystem::path aside = sibling(target_, "old");
  if (replacing && std::rename(target_.c_str(), aside.c_str()) != 0)
    throw FileError("cannot replace the folder '" + target_.string() + "': " + errno_text());
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const std::string error = errno_text();
    if (replacing)
      (void)std::rename(aside.c_str(), target_.c_str());  // as it was
    throw FileError("cannot replace the folder '" + target_.string() + "': " + error);
  }
  committed_ = true;
  fsync_path(target_.has_parent_path() ? target_.parent_path() : ".", true);
  if (replacing)
    std::filesystem::remove_all(aside, ec);  // the new folder is in place; a leftover is harmless
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  AtomicReplacement replacement(path);
  {
    std::ofstream out(replacement.temporary(), std::ios::binary | std::ios::trunc);
    if (!out) {
      throw FileError("cannot create '" + replacement.temporary().string() + "': " + errno_text());
    }
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      throw FileError("cannot write '" + path.string() + "' (disk full?): " + errno_text());
    }
  }
  replacement.commit();
}

std::string read_text_file(const std::filesystem::path& path, std::uintmax_t largest_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_directory(status))
    throw FileError("'" + path.string() + "' is a folder; expected a text file");
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw FileError("'" + path.string() +
                    "' is not a regular file (a device or a pipe); expected a text file");
  if (const auto bytes = std::filesystem::file_size(path, ec); !ec && bytes > largest_bytes)
    throw FileError("'" + path.string() + "' is " + std::to_string(bytes) +
                    " bytes; expected a text file of at most " + std::to_string(largest_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FileError("cannot open '" + path.string() + "': " + errno_text());
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    throw FileError("cannot read '" + path.string() + "': " + errno_text());
  }
  return buffer.str();
}

}  // namespace burrow::io
