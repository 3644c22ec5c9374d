#pragma once
// Include this instead of <doctest/doctest.h>: it teaches doctest to print mapfix types in
// failure messages, and gives the data-set paths the build passes in.
#include <doctest/doctest.h>

#include <ostream>
#include <string>

#include "mapfix/base/status.hpp"

namespace mapfix {
inline std::ostream& operator<<(std::ostream& os, Status s) { return os << statusString(s); }
}  // namespace mapfix

namespace mapfix::test {
// Root of Debian's visp-images-data (scripts/deps.sh data); tests that need it skip when absent.
inline std::string vispData(const std::string& relative) { return std::string(MAPFIX_VISP_DATA) + "/" + relative; }
inline std::string testData(const std::string& relative) { return std::string(MAPFIX_TEST_DATA) + "/" + relative; }
}  // namespace mapfix::test
