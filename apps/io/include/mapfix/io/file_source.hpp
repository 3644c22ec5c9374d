#pragma once
// Where model files come from: the disk, or memory (tests and fuzzers, which must never touch the
// disk). Include paths (`load("...")` in .cao) are resolved lexically against the including file.
#include <map>
#include <string>

namespace mapfix::io {

class FileSource {
 public:
  virtual ~FileSource() = default;
  // The whole file; false when it cannot be read.
  virtual bool read(const std::string& path, std::string* contents) = 0;
};

class DiskFileSource : public FileSource {
 public:
  bool read(const std::string& path, std::string* contents) override;
};

class MemoryFileSource : public FileSource {
 public:
  void add(const std::string& path, const std::string& contents) { files_[normalizePath(path)] = contents; }
  bool read(const std::string& path, std::string* contents) override;
  static std::string normalizePath(const std::string& path);

 private:
  std::map<std::string, std::string> files_;
};

// `relative` seen from the directory of `including_file` (unchanged when absolute), with "." and
// "dir/.." removed lexically.
std::string resolveIncludePath(const std::string& including_file, const std::string& relative);
std::string normalizePath(const std::string& path);

}  // namespace mapfix::io
