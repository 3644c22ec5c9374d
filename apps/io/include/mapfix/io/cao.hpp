#pragma once
// ViSP's .cao model format, versions 1 and 2 (vpMbTracker::loadCAOModel): a "V1" header, then
// load("file.cao"[, t=[x;y;z], tu=[a;b;c]]) includes resolved against the including file, then
// counted sections: points, segments, face segments, face points, cylinders, circles (the last
// two may be absent in old files). '#' starts a comment; a record may end in key=value
// parameters, of which name= is kept. Cylinders and circles are parsed and listed in
// SceneData::unsupported. Any malformed input is a LoadError with file and line.
#include <string>

#include <Eigen/Core>

#include "mapfix/io/file_source.hpp"
#include "mapfix/io/scene_data.hpp"

namespace mapfix::io {

// Loads `path` (through `source`) and everything it includes, placed by model_T_file.
bool loadCao(const std::string& path, FileSource& source, const Eigen::Matrix4d& model_T_file,
             SceneBuilder* builder, LoadError* error);

// The same for a file already in memory, named `path` for messages and include resolution.
bool parseCao(const std::string& text, const std::string& path, FileSource& source,
              const Eigen::Matrix4d& model_T_file, SceneBuilder* builder, LoadError* error);

}  // namespace mapfix::io
