// The guards of a user's files: file identity, the project lock, stale temporaries, and
// folders written whole or not at all.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/file_guard.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

/// A fresh folder of this process's own, removed at the end of the test.
class Folder {
 public:
  explicit Folder(const std::string& name)
      : path_(fs::temp_directory_path() / ("burrow-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Folder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  Folder(const Folder&) = delete;
  Folder& operator=(const Folder&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A process id that is not running: a child that has exited and been reaped.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0)
    ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(FileGuard, SameFileSeesThroughLinksAndSpellings) {
  const Folder dir("file-guard-same");
  write(dir.path() / "a.tif", "scan");
  write(dir.path() / "b.tif", "scan");
  fs::create_hard_link(dir.path() / "a.tif", dir.path() / "hard.tif");
  fs::create_symlink(dir.path() / "a.tif", dir.path() / "soft.tif");
  EXPECT_TRUE(io::same_file(dir.path() / "a.tif", dir.path() / "hard.tif"));
  EXPECT_TRUE(io::same_file(dir.path() / "a.tif", dir.path() / "soft.tif"));
  EXPECT_TRUE(io::same_file(dir.path() / "a.tif", dir.path() / "." / "a.tif"));
  EXPECT_FALSE(io::same_file(dir.path() / "a.tif", dir.path() / "b.tif"));  // same content
  // Not there yet: the same when the paths are.
  EXPECT_TRUE(io::same_file(dir.path() / "new.csv", dir.path() / "sub" / ".." / "new.csv"));
  EXPECT_FALSE(io::same_file(dir.path() / "new.csv", dir.path() / "other.csv"));
}

TEST(FileGuard, AStampChangesWhenTheFileIsReplaced) {
  const Folder dir("file-guard-stamp");
  const fs::path p = dir.path() / "p.burrow";
  EXPECT_FALSE(io::stamp_of(p).exists);
  io::write_file_atomically(p, "one");
  const io::FileStamp first = io::stamp_of(p);
  EXPECT_TRUE(first.exists);
  EXPECT_EQ(io::stamp_of(p), first);
  io::write_file_atomically(p, "two");  // same size, new inode
  EXPECT_NE(io::stamp_of(p), first);
}

TEST(FileGuard, ASecondWriterIsRefusedNamingTheFirstUntilItLetsGo) {
  const Folder dir("file-guard-lock");
  const fs::path p = dir.path() / "p.burrow";
  {
    const io::ProjectLock first = io::ProjectLock::acquire(p, "burrow-cli simulate");
    std::string held_by;
    EXPECT_FALSE(io::ProjectLock::try_acquire(p, "burrow-cli tunnels", &held_by).has_value());
    EXPECT_NE(held_by.find("burrow-cli simulate (process " + std::to_string(::getpid())),
              std::string::npos)
        << held_by;
    try {
      (void)io::ProjectLock::acquire(p, "burrow-cli tunnels");
      ADD_FAILURE() << "a second writer got the lock";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("p.burrow' is being written by burrow-cli simulate"), std::string::npos)
          << what;
    }
    // Another project in the same folder is not locked.
    EXPECT_TRUE(io::ProjectLock::try_acquire(dir.path() / "q.burrow", "x").has_value());
  }
  // Released, the note of who held it goes too: a later holder that is not Burrow (and
  // writes none) is not named as the last one.
  EXPECT_EQ(fs::file_size(io::ProjectLock::lock_path(p)), 0u);
  EXPECT_TRUE(io::ProjectLock::try_acquire(p, "burrow-cli tunnels").has_value());
  // The lock is not the project: locking never creates or touches it.
  EXPECT_FALSE(fs::exists(p));
}

TEST(FileGuard, TemporariesOfDeadProcessesAreRemovedOthersKept) {
  const Folder dir("file-guard-stale");
  const fs::path p = dir.path() / "p.burrow";
  write(p, "project");
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(::getpid());
  write(dir.path() / (".p.burrow.tmp-" + dead + "-0"), "half a save");
  fs::create_directories(dir.path() / (".p.burrow.tmp-" + dead + "-1") / "frames");
  write(dir.path() / (".p.burrow.tmp-" + alive + "-7"), "a save under way");
  write(dir.path() / (".q.burrow.tmp-" + dead + "-0"), "another file's");
  write(dir.path() / (".p.burrow.tmp-" + dead), "not a temporary's name");
  write(dir.path() / (".p.burrow.tmp-" + dead + "-2"), "written a moment ago");
  // Left an hour ago; the last one just now (a process elsewhere sharing the folder).
  for (const auto& entry : fs::directory_iterator(dir.path()))
    if (entry.path().filename() != ".p.burrow.tmp-" + dead + "-2")
      fs::last_write_time(entry.path(), fs::file_time_type::clock::now() - std::chrono::hours(1));
  io::remove_stale_temporaries(p);
  EXPECT_FALSE(fs::exists(dir.path() / (".p.burrow.tmp-" + dead + "-0")));
  EXPECT_FALSE(fs::exists(dir.path() / (".p.burrow.tmp-" + dead + "-1")));
  EXPECT_TRUE(fs::exists(dir.path() / (".p.burrow.tmp-" + alive + "-7")));
  EXPECT_TRUE(fs::exists(dir.path() / (".q.burrow.tmp-" + dead + "-0")));
  EXPECT_TRUE(fs::exists(dir.path() / (".p.burrow.tmp-" + dead)));
  EXPECT_TRUE(fs::exists(dir.path() / (".p.burrow.tmp-" + dead + "-2")));
  EXPECT_EQ(read(p), "project");
}

TEST(FileGuard, AFolderIsReplacedWholeOrNotAtAll) {
  const Folder dir("file-guard-folder");
  const fs::path target = dir.path() / "exp";
  fs::create_directories(target / "frames");
  write(target / "frames" / "frame-003.tif", "old frame 3");
  write(target / "truth.h5", "old truth");
  {
    io::AtomicFolder folder(target);
    write(folder.temporary() / "truth.h5", "new truth");
    // Dropped without a commit (a cancel, a failure): the old folder is as it was.
  }
  EXPECT_EQ(read(target / "truth.h5"), "old truth");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  {
    io::AtomicFolder folder(target);
    fs::create_directories(folder.temporary() / "frames");
    write(folder.temporary() / "frames" / "frame-001.tif", "new frame 1");
    write(folder.temporary() / "truth.h5", "new truth");
    folder.commit();
  }
  EXPECT_EQ(read(target / "truth.h5"), "new truth");
  EXPECT_TRUE(fs::exists(target / "frames" / "frame-001.tif"));
  EXPECT_FALSE(fs::exists(target / "frames" / "frame-003.tif"));  // nothing of the old one
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(FileGuard, AFolderSetAsideByAProcessThatDiedIsPutBack) {
  // Killed between commit's two renames: the old folder aside, nothing in its place.
  const Folder dir("file-guard-aside");
  const fs::path target = dir.path() / "exp";
  const fs::path aside = dir.path() / (".exp.old-" + std::to_string(dead_pid()) + "-0");
  fs::create_directories(aside);
  write(aside / "truth.h5", "old truth");
  fs::last_write_time(aside, fs::file_time_type::clock::now() - std::chrono::hours(1));
  io::remove_stale_temporaries(target);
  EXPECT_EQ(read(target / "truth.h5"), "old truth");
  EXPECT_FALSE(fs::exists(aside));
}

}  // namespace
}  // namespace burrow
