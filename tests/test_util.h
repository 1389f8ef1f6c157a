#pragma once

// Shared test helpers: source-tree paths injected by CMake (never the
// working directory) and a per-test temporary directory.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace monofrontier::testing {

// Absolute path of a file in the source tree, e.g. SourcePath("worlds/desk.yaml").
inline std::string SourcePath(const std::string& relative) {
  return std::string(MF_SOURCE_DIR) + "/" + relative;
}

// Absolute path of the built `monofrontier` program.
inline std::string ProgramPath() { return std::string(MF_BINARY_DIR) + "/bin/monofrontier"; }

// A fresh empty directory for the running test, removed on destruction.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / ("monofrontier_test_" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path() const { return path_.string(); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace monofrontier::testing
