#pragma once
// A per-test temporary directory, removed when the test ends.

#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace pdrig::test {

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "pdrig-";
    if (info) {
      name += info->test_suite_name();
      name += '-';
      name += info->name();
    }
    name += '-' + std::to_string(std::random_device{}());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& leaf) const { return path_ / leaf; }

 private:
  std::filesystem::path path_;
};

/// Runs a shell command and returns its stdout; fails the test on a non-zero exit.
std::string run_command(const std::string& command, int* exit_code = nullptr);

}  // namespace pdrig::test
