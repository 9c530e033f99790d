#include "burrow/io/file_guard.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <string>
#include <system_error>
#include <vector>

#include "burrow/error.h"

namespace burrow::io {

namespace fs = std::filesystem;

FileStamp stamp_of(const fs::path& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0)
    return {};
  FileStamp out;
  out.exists = true;
  out.device = static_cast<std::uint64_t>(s.st_dev);
  out.inode = static_cast<std::uint64_t>(s.st_ino);
  out.size = static_cast<std::uint64_t>(s.st_size);
  out.modified_ns = static_cast<std::int64_t>(s.st_mtim.tv_sec) * 1'000'000'000 + s.st_mtim.tv_nsec;
  return out;
}

bool same_file(const fs::path& a, const fs::path& b) {
  const FileStamp sa = stamp_of(a), sb = stamp_of(b);
  if (sa.exists && sb.exists)
    return sa.device == sb.device && sa.inode == sb.inode;
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ea);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), eb);
  return !ea && !eb && ca == cb;
}

fs::path ProjectLock::lock_path(const fs::path& project) {
  const fs::path directory = project.has_parent_path() ? project.parent_path() : fs::path(".");
  return directory / ("." + project.filename().string() + ".lock");
}

std::optional<ProjectLock> ProjectLock::try_acquire(const fs::path& project,
                                                    std::string_view holder, std::string* held_by) {
  const fs::path path = lock_path(project);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw FileError("'" + project.string() + "': cannot create its lock file '" + path.string() +
                    "': " + std::strerror(errno) + "; expected a folder you can write to");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error != EWOULDBLOCK) {
      ::close(fd);
      throw FileError("'" + project.string() + "': cannot lock '" + path.string() +
                      "': " + std::strerror(error));
    }
    if (held_by != nullptr) {
      char text[512]{};
      const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
      std::string who(text, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!who.empty() && (who.back() == '\n' || who.back() == '\0'))
        who.pop_back();
      *held_by = who.empty() ? "another process" : who;
    }
    ::close(fd);
    return std::nullopt;
  }
  // Who holds it, for the message a second writer gets.
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char since[32]{};
  std::tm local{};
  ::localtime_r(&now, &local);
  std::strftime(since, sizeof since, "%Y-%m-%d %H:%M:%S", &local);
  const std::string who =
      std::string(holder) + " (process " + std::to_string(::getpid()) + ", since " + since + ")\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, who.data(), who.size(), 0) < 0) {
    // The lock holds without the note; a second writer is told less.
  }
  return ProjectLock(fd);
}

ProjectLock ProjectLock::acquire(const fs::path& project, std::string_view holder) {
  std::string held_by;
  std::optional<ProjectLock> lock = try_acquire(project, holder, &held_by);
  if (!lock)
    throw FileError("'" + project.string() + "' is being written by " + held_by +
                    "; wait until it has finished, or stop it, then run this again");
  return std::move(*lock);
}

ProjectLock::ProjectLock(ProjectLock&& other) noexcept : fd_(other.fd_) {
  other.fd_ = -1;
}

ProjectLock& ProjectLock::operator=(ProjectLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

ProjectLock::~ProjectLock() {
  release();
}

void ProjectLock::release() noexcept {
  if (fd_ < 0)
    return;
  // The note of who holds it goes with the lock: a later holder that writes none (a
  // program that is not Burrow) must not be named as this one.
  (void)::ftruncate(fd_, 0);
  ::close(fd_);  // releases the flock
  fd_ = -1;
}

namespace {

/// The process id in a temporary's name `.NAME.KIND-PID-N` after `prefix` (`.NAME.KIND-`),
/// or 0 when the name is not one.
long temporary_owner(const std::string& name, const std::string& prefix) {
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0)
    return 0;
  const char* first = name.data() + prefix.size();
  const char* last = name.data() + name.size();
  long pid = 0;
  const auto [end, error] = std::from_chars(first, last, pid);
  if (error != std::errc() || end == last || *end != '-' || pid <= 0)
    return 0;
  long counter = 0;
  const auto [tail, counter_error] = std::from_chars(end + 1, last, counter);
  return counter_error == std::errc() && tail == last ? pid : 0;
}

bool process_is_dead(long pid) {
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

/// Not written to for ten minutes: a process id is only this machine's (another machine,
/// or container, writing into a shared folder has its own), and a temporary being written
/// changes every few seconds.
bool untouched_for_a_while(const fs::path& path) {
  std::error_code ec;
  const auto written = fs::last_write_time(path, ec);
  return !ec && fs::file_time_type::clock::now() - written > std::chrono::minutes(10);
}

}  // namespace

void remove_stale_temporaries(const fs::path& target) {
  const fs::path directory = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string name = target.filename().string();
  const std::string temporary = "." + name + ".tmp-", previous = "." + name + ".old-";
  std::vector<fs::path> stale, replaced;
  std::error_code ec;
  fs::directory_iterator it(directory, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    if (entry.size() < 2 || entry[0] != '.')
      continue;
    if (const long pid = temporary_owner(entry, temporary);
        pid > 0 && process_is_dead(pid) && untouched_for_a_while(it->path()))
      stale.push_back(it->path());
    else if (const long old = temporary_owner(entry, previous);
             old > 0 && process_is_dead(old) && untouched_for_a_while(it->path()))
      replaced.push_back(it->path());
  }
  std::error_code ignored;
  for (const fs::path& path : stale)
    fs::remove_all(path, ignored);
  // A folder that AtomicFolder::commit set aside, its process dead between the two
  // renames: put back when nothing took its place, else the old one, removed.
  for (const fs::path& path : replaced) {
    if (!fs::exists(target, ignored))
      fs::rename(path, target, ignored);
    else
      fs::remove_all(path, ignored);
  }
}

}  // namespace burrow::io
