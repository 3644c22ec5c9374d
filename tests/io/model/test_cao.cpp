#include <fstream>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/cao.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::io::LoadError;
using mapfix::io::MemoryFileSource;
using mapfix::io::SceneBuilder;
using mapfix::io::SceneData;

// Parses one in-memory file (plus whatever `files` holds for its includes).
bool parse(const std::string& text, SceneData* scene, LoadError* error, MemoryFileSource files = {},
           const std::string& name = "models/main.cao") {
  SceneBuilder builder;
  if (!mapfix::io::parseCao(text, name, files, Eigen::Matrix4d::Identity(), &builder, error)) return false;
  *scene = builder.finish(mapfix::io::SceneOptions());
  return true;
}

const char* const kSquare =
    "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 3 name=square\n0\n0\n";

bool haveVisp(const std::string& rel) { return std::ifstream(mapfix::test::vispData(rel)).good(); }

}  // namespace

TEST_CASE("cao: ViSP's cube.cao: 8 points, 6 faces, 12 edges, outward normals") {
  if (!haveVisp("mbt/cube.cao")) return;
  SceneData scene;
  LoadError error;
  mapfix::io::ModelLoadOptions options;
  REQUIRE(mapfix::io::loadModel({{mapfix::test::vispData("mbt/cube.cao")}}, options, &scene, &error));
  CHECK(scene.vertices.size() == 8);
  CHECK(scene.faces.size() == 6);
  CHECK(scene.triangles.size() == 12);
  CHECK(scene.edges.size() == 12);
  const Eigen::Vector3d centre(-0.042, 0.042, 0.042);
  for (const mapfix::Face& f : scene.faces) {
    const Eigen::Vector3d p = scene.vertices[scene.loop_indices[scene.loops[f.first_loop].first]];
    CHECK(f.normal.dot(p - centre) > 0);  // points out of the cube
  }
  for (const mapfix::ModelEdge& e : scene.edges) CHECK(e.faceCount() == 2);
}

TEST_CASE("cao: Castle-simu's chateau.cao loads its two parts; cube.cao is placed") {
  if (!haveVisp("mbt-depth/Castle-simu/Models/chateau.cao")) return;
  Eigen::Matrix4d cube_placement;
  cube_placement << -1, 0, 0, -0.2, 0, 0, 1, 0.12, 0, 1, 0, -0.15, 0, 0, 0, 1;
  const std::string dir = mapfix::test::vispData("mbt-depth/Castle-simu/Models/");
  SceneData scene;
  LoadError error;
  mapfix::io::ModelLoadOptions options;
  options.scene.up = mapfix::upVector(mapfix::UpAxis::kPosY);
  REQUIRE(mapfix::io::loadModel({{dir + "chateau.cao"}, {dir + "cube.cao", cube_placement}}, options, &scene, &error));
  CHECK(scene.faces.size() == 1 + 4 + 4);  // floor, tower's four walls, cube's four faces
  CHECK(scene.face_names[0] == "floor");
  CHECK(scene.face_names[1] == "tower_front");
  CHECK(scene.face_sources[0].file.find("chateau_parts/chateau_floor.cao") != std::string::npos);
  CHECK(scene.face_sources[0].line == 25);
  // cube.cao's first point (0.05, 0.05, -0.05) after the placement.
  CHECK((scene.vertices[6 + 8] - Eigen::Vector3d(-0.25, 0.07, -0.1)).norm() < 1e-12);
  CHECK(scene.unsupported.empty());
  int vertical = 0;
  for (const mapfix::ModelEdge& e : scene.edges) vertical += e.direction == mapfix::EdgeDirection::kVertical;
  CHECK(vertical == 4 + 4);  // the tower's four corners; the cube's four (two of them outlines: no back face)
}

TEST_CASE("cao: face points, names, comments and trailing parameters") {
  SceneData scene;
  LoadError error;
  REQUIRE(parse(std::string("# header comment\n") + kSquare, &scene, &error));
  REQUIRE(scene.faces.size() == 1);
  CHECK(scene.face_names[0] == "square");
  CHECK(scene.faces[0].normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(scene.edges.size() == 4);
  CHECK(scene.triangles.size() == 2);
}

TEST_CASE("cao: segments, face segments chained into a loop, free segments kept as lines") {
  const std::string text =
      "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
      "5\n0 1\n2 1\n2 3 name=top\n0 3\n0 2 name=diagonal\n"
      "1\n4 0 1 2 3 name=from_segments\n"
      "0\n0\n0\n";
  SceneData scene;
  LoadError error;
  REQUIRE(parse(text, &scene, &error));
  REQUIRE(scene.faces.size() == 1);
  CHECK(scene.face_names[0] == "from_segments");
  CHECK(scene.faces[0].loop_count == 1);
  CHECK(scene.loops[0].count == 4);
  // The four face edges plus the free diagonal (which lies inside the face, but ViSP tracks it).
  REQUIRE(scene.edges.size() == 5);
  int free_lines = 0;
  for (const mapfix::ModelEdge& e : scene.edges) free_lines += e.faceCount() == 0;
  CHECK(free_lines == 1);
}

TEST_CASE("cao: cylinders and circles are parsed and reported as unsupported, with their lines") {
  const std::string text =
      "V1\n3\n0 0 0\n0 0 1\n1 0 0\n0\n0\n0\n"
      "1\n0 1 0.25 name=pipe\n"
      "2\n0.5 0 1 2\n0.1 0 1 2 name=disc\n";
  SceneData scene;
  LoadError error;
  REQUIRE(parse(text, &scene, &error));
  REQUIRE(scene.unsupported.size() == 3);
  CHECK(scene.unsupported[0].kind == "cylinder");
  CHECK(scene.unsupported[0].name == "pipe");
  CHECK(scene.unsupported[0].where.line == 10);
  CHECK(scene.unsupported[1].kind == "circle");
  CHECK(scene.unsupported[2].name == "disc");
  CHECK(scene.unsupported[2].where.line == 13);
}

TEST_CASE("cao: old files may stop after the face points") {
  SceneData scene;
  LoadError error;
  CHECK(parse("V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 3\n", &scene, &error));
}

TEST_CASE("cao: V2 points carry image coordinates") {
  SceneData scene;
  LoadError error;
  REQUIRE(parse("V2\n3\n0 0 0 10 20\n1 0 0 11 21\n0 1 0 12 22\n0\n0\n1\n3 0 1 2\n0\n0\n", &scene, &error));
  CHECK(scene.vertices[1].isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST_CASE("cao: load() resolves relative to the including file and applies t= and tu=") {
  MemoryFileSource files;
  files.add("models/parts/square.cao", kSquare);
  SceneData scene;
  LoadError error;
  const std::string main_file =
      "V1\nload(\"parts/square.cao\", t=[1; 2; 3], tu=[0; 0; 90deg])\n0\n0\n0\n0\n0\n0\n";
  REQUIRE(parse(main_file, &scene, &error, files));
  INFO(error.toString());
  REQUIRE(scene.vertices.size() == 4);
  // (1, 0, 0) rotated 90 degrees about z, then shifted.
  CHECK((scene.vertices[1] - Eigen::Vector3d(1, 3, 3)).norm() < 1e-12);
  CHECK(scene.face_sources[0].file == "models/parts/square.cao");
}

TEST_CASE("cao: bad input is an error with file and line, never a crash") {
  struct Case {
    const char* what;
    std::string text;
    int line;
  };
  const Case cases[] = {
      {"missing header", "4\n0 0 0\n", 1},
      {"truncated points", "V1\n4\n0 0 0\n1 0 0\n1 1 0\n", 5},
      {"bad number", "V1\n1\n0 zero 0\n", 3},
      {"NaN coordinate", "V1\n1\n0 nan 0\n", 3},
      {"infinite coordinate", "V1\n1\n0 1e999 0\n", 3},
      {"point index out of range", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n0\n0\n1\n3 0 1 7\n0\n0\n", 9},
      {"segment index out of range", "V1\n2\n0 0 0\n1 0 0\n1\n0 2\n", 6},
      {"face segment index out of range", "V1\n2\n0 0 0\n1 0 0\n1\n0 1\n1\n3 0 1 5\n", 8},
      {"open face segments", "V1\n3\n0 0 0\n1 0 0\n0 1 0\n2\n0 1\n1 2\n1\n2 0 1\n", 10},
      {"degenerate face", "V1\n3\n0 0 0\n1 0 0\n2 0 0\n0\n0\n1\n3 0 1 2\n0\n0\n", 9},
      {"negative count", "V1\n-1\n", 2},
      {"huge count", "V1\n99999999999999999999\n", 2},
      {"trailing garbage", std::string(kSquare) + "junk\n", 13},
      {"missing include", "V1\nload(\"nowhere.cao\")\n0\n", 2},
      {"malformed include", "V1\nload(nowhere.cao)\n0\n", 2},
  };
  for (const Case& c : cases) {
    SceneData scene;
    LoadError error;
    INFO(c.what << ": " << error.toString());
    CHECK_FALSE(parse(c.text, &scene, &error));
    CHECK(error.where.file == "models/main.cao");
    CHECK(error.where.line == c.line);
    CHECK(!error.message.empty());
  }
}

TEST_CASE("cao: an include cycle is an error naming the file and line of the load()") {
  MemoryFileSource files;
  files.add("models/a.cao", "V1\nload(\"b.cao\")\n0\n0\n0\n0\n");
  files.add("models/b.cao", "V1\n# comment\nload(\"./a.cao\")\n0\n0\n0\n0\n");
  SceneData scene;
  LoadError error;
  SceneBuilder builder;
  CHECK_FALSE(mapfix::io::loadCao("models/a.cao", files, Eigen::Matrix4d::Identity(), &builder, &error));
  CHECK(error.where.file == "models/b.cao");
  CHECK(error.where.line == 3);
  CHECK(error.message.find("cycle") != std::string::npos);
}
