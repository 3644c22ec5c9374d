#pragma once
// A fresh directory under /tmp for one test, removed with its contents when the test ends.
// `path` is empty when mkdtemp fails (the test's REQUIRE on it says so), so a failure never turns
// the removal onto /tmp itself.
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace mapfix::test {

struct TempDir {
  std::string path;
  explicit TempDir(const std::string& prefix = "mapfix_test") {
    std::string pattern = "/tmp/" + prefix + "_XXXXXX";
    if (::mkdtemp(pattern.data()) != nullptr) path = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace mapfix::test
