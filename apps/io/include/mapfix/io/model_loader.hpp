#pragma once
// One scene from several model files (.cao, .obj), each with its own placement model_T_file.
//
//   std::vector<ModelFile> files = {{"chateau.cao"}, {"cube.cao", cube_placement}};
//   SceneData scene;
//   LoadError error;
//   if (!loadModel(files, options, &scene, &error)) { print error.toString(); }
//   if (!scene.unsupported.empty()) { say which primitives were not used; }
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapfix/io/file_source.hpp"
#include "mapfix/io/obj.hpp"
#include "mapfix/io/scene_data.hpp"

namespace mapfix::io {

struct ModelFile {
  std::string path;
  Eigen::Matrix4d model_T_file = Eigen::Matrix4d::Identity();
};

struct ModelLoadOptions {
  SceneOptions scene;
  ObjOptions obj;
};

bool loadModel(const std::vector<ModelFile>& files, FileSource& source, const ModelLoadOptions& options,
               SceneData* scene, LoadError* error);
// Reads from the disk.
bool loadModel(const std::vector<ModelFile>& files, const ModelLoadOptions& options, SceneData* scene,
               LoadError* error);

}  // namespace mapfix::io
