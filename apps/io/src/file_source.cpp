#include "mapfix/io/file_source.hpp"

#include <fstream>
#include <sstream>
#include <vector>

namespace mapfix::io {

bool DiskFileSource::read(const std::string& path, std::string* contents) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return false;
  *contents = ss.str();
  return true;
}

bool MemoryFileSource::read(const std::string& path, std::string* contents) {
  const auto it = files_.find(normalizePath(path));
  if (it == files_.end()) return false;
  *contents = it->second;
  return true;
}

std::string MemoryFileSource::normalizePath(const std::string& path) { return io::normalizePath(path); }

std::string normalizePath(const std::string& path) {
  const bool absolute = !path.empty() && path[0] == '/';
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string part = path.substr(start, end - start);
    if (part == "..") {
      if (!parts.empty() && parts.back() != "..") parts.pop_back();
      else if (!absolute) parts.push_back(part);
    } else if (!part.empty() && part != ".") {
      parts.push_back(part);
    }
    start = end + 1;
  }
  std::string out = absolute ? "/" : "";
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? "/" : "") + parts[i];
  return out.empty() ? "." : out;
}

std::string resolveIncludePath(const std::string& including_file, const std::string& relative) {
  if (!relative.empty() && relative[0] == '/') return normalizePath(relative);
  const std::size_t slash = including_file.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : including_file.substr(0, slash + 1);
  return normalizePath(dir + relative);
}

}  // namespace mapfix::io
