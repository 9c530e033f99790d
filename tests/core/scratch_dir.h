#pragma once
// A folder of this test process's own under the temporary directory, removed when its
// tests end (CTest runs each test in a process of its own, so each has a folder).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>

namespace burrow::testing {

inline std::filesystem::path process_scratch_dir(const std::string& prefix) {
  return std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
}

/// Registered once per test file that uses process_scratch_dir(prefix).
class RemoveScratchDir : public ::testing::Environment {
 public:
  explicit RemoveScratchDir(std::string prefix) : prefix_(std::move(prefix)) {}
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(process_scratch_dir(prefix_), ignored);
  }

 private:
  std::string prefix_;
};

}  // namespace burrow::testing
