#pragma once
// A file with the given text under /tmp for the node's configuration tests; its path.
#include <stdlib.h>

#include <cstdio>
#include <string>

#include "mapfix_test.hpp"

namespace mapfix::test {

inline std::string writeTempFile(const std::string& text) {
  char path[] = "/tmp/mapfix_node_cfg_XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  std::FILE* f = fdopen(fd, "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

}  // namespace mapfix::test
