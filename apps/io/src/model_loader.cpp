#include "mapfix/io/model_loader.hpp"

#include <algorithm>
#include <cctype>

#include "mapfix/io/cao.hpp"

namespace mapfix::io {

namespace {

std::string lowerExtension(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace

bool loadModel(const std::vector<ModelFile>& files, FileSource& source, const ModelLoadOptions& options,
               SceneData* scene, LoadError* error) {
  SceneBuilder builder;
  for (const ModelFile& f : files) {
    const std::string ext = lowerExtension(f.path);
    if (ext == "cao") {
      if (!loadCao(f.path, source, f.model_T_file, &builder, error)) return false;
    } else if (ext == "obj") {
      std::string text;
      if (!source.read(normalizePath(f.path), &text)) {
        *error = LoadError{SourceRef{f.path, 0}, "cannot read file"};
        return false;
      }
      if (!parseObj(text, f.path, f.model_T_file, options.obj, &builder, error)) return false;
    } else {
      *error = LoadError{SourceRef{f.path, 0}, "unknown model format (expected .cao or .obj)"};
      return false;
    }
  }
  *scene = builder.finish(options.scene);
  return true;
}

bool loadModel(const std::vector<ModelFile>& files, const ModelLoadOptions& options, SceneData* scene,
               LoadError* error) {
  DiskFileSource disk;
  return loadModel(files, disk, options, scene, error);
}

}  // namespace mapfix::io
