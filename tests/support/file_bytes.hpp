#pragma once
// Whole files as bytes, for tests that corrupt, copy or compare what a writer wrote.
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace mapfix::test {

// The file's bytes; empty when it cannot be read (the test's comparison then says so).
inline std::vector<std::uint8_t> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

}  // namespace mapfix::test
