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

}  // namespace

AtomicReplacement::AtomicReplacement(std::filesystem::path target) : target_(std::move(target)) {
  // Unique per process and per object, in the target's directory so that rename is atomic.
  static std::atomic<unsigned> counter{0};
  const auto directory = target_.has_parent_path() ? target_.parent_path() : ".";
  temporary_ = directory / ("." + target_.filename().string() + ".tmp-" +
                            std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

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

std::string read_text_file(const std::filesystem::path& path) {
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
