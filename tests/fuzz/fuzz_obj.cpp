// libFuzzer target for the Wavefront OBJ parser and the TIN-to-polygon merge behind it
// (apps/io/include/mapfix/io/obj.hpp, tin.hpp): any bytes must load or fail with a located error.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mapfix/io/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (bool merge : {false, true}) {
    mapfix::io::SceneBuilder builder;
    mapfix::io::LoadError error;
    mapfix::io::ObjOptions options;
    options.merge_coplanar = merge;
    if (!mapfix::io::parseObj(text, "fuzz.obj", Eigen::Matrix4d::Identity(), options, &builder, &error)) {
      if (error.message.empty() || error.where.line <= 0) std::abort();
      continue;
    }
    const mapfix::io::SceneData scene = builder.finish(mapfix::io::SceneOptions());
    for (const mapfix::FaceLoop& l : scene.loops) {
      if (std::size_t(l.first) + l.count > scene.loop_indices.size()) std::abort();
    }
    for (std::uint32_t v : scene.loop_indices) {
      if (v >= scene.vertices.size()) std::abort();
    }
  }
  return 0;
}
