// A folder of the running test under the system's temp directory, emptied when it is made and
// removed when it goes: TempDir dir{"swatchd-spirv-cache-", /*create=*/true}.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace swatchd::test {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& prefix, bool create = false) {
    path = std::filesystem::temp_directory_path() /
           (prefix + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path);
    if (create) std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace swatchd::test
