#pragma once
// Wavefront OBJ, the geometry subset: `v x y z [w]`, `f` with 3+ vertex references of the forms
// i, i/t, i//n, i/t/n (negative indices count back from the last vertex), `l` polylines (free
// segments), `g`/`o` names, '#' comments. Texture, normal, smoothing and material statements
// are skipped; free-form geometry (curv, surf, ...) is listed in SceneData::unsupported.
// With merge_coplanar, faces are triangulated and regrouped into planar polygons (tin.hpp), the
// form building models exported as TINs need.
#include <string>

#include <Eigen/Core>

#include "mapfix/io/scene_data.hpp"
#include "mapfix/io/tin.hpp"

namespace mapfix::io {

struct ObjOptions {
  bool merge_coplanar = true;
  TinOptions tin;
};

bool parseObj(const std::string& text, const std::string& path, const Eigen::Matrix4d& model_T_file,
              const ObjOptions& options, SceneBuilder* builder, LoadError* error);

}  // namespace mapfix::io
