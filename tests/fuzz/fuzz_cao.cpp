// libFuzzer target for the ViSP .cao parser (apps/io/include/mapfix/io/cao.hpp): any bytes must
// load or fail with a located error; never crash, hang or touch the disk. Includes resolve
// through a MemoryFileSource that holds the input itself (include cycles) and a small part.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mapfix/io/cao.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mapfix::io::MemoryFileSource files;
  files.add("m/main.cao", text);
  files.add("m/parts/part.cao", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 2\n0\n0\n");
  files.add("m/self.cao", text);
  mapfix::io::SceneBuilder builder;
  mapfix::io::LoadError error;
  if (!mapfix::io::loadCao("m/main.cao", files, Eigen::Matrix4d::Identity(), &builder, &error)) {
    if (error.message.empty() || error.where.file.empty()) std::abort();
    return 0;
  }
  const mapfix::io::SceneData scene = builder.finish(mapfix::io::SceneOptions());
  for (const mapfix::Triangle& t : scene.triangles) {
    for (std::uint32_t v : t.v) {
      if (v >= scene.vertices.size()) std::abort();
    }
    if (t.face >= scene.faces.size()) std::abort();
  }
  for (const mapfix::ModelEdge& e : scene.edges) {
    if (!e.p_model[0].allFinite() || !e.p_model[1].allFinite()) std::abort();
  }
  return 0;
}
