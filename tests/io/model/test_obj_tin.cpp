#include <algorithm>
#include <cmath>

#include "mapfix/io/obj.hpp"
#include "mapfix/io/tin.hpp"
#include "mapfix_test.hpp"
#include "model_fixtures.hpp"

namespace {

using mapfix::io::LoadError;
using mapfix::io::SceneData;

bool parseObj(const std::string& text, SceneData* scene, LoadError* error, bool merge = true) {
  mapfix::io::SceneBuilder builder;
  mapfix::io::ObjOptions options;
  options.merge_coplanar = merge;
  if (!mapfix::io::parseObj(text, "test.obj", Eigen::Matrix4d::Identity(), options, &builder, error)) return false;
  *scene = builder.finish(mapfix::io::SceneOptions());
  return true;
}

// The TIN input of an OBJ text: its vertices and triangles.
struct Tin {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

Tin tinOf(const std::string& obj) {
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(obj, &scene, &error, false));
  Tin t;
  t.vertices = scene.vertices;
  for (const mapfix::Triangle& tri : scene.triangles) t.triangles.push_back({tri.v[0], tri.v[1], tri.v[2]});
  return t;
}

double loopArea(const Tin& t, const std::vector<std::uint32_t>& loop, const Eigen::Vector3d& normal) {
  return 0.5 * mapfix::io::loopAreaVector(t.vertices, loop).dot(normal);
}

}  // namespace

TEST_CASE("obj: quads, v/vt/vn and negative references, groups, comments") {
  const std::string text =
      "# a unit square and a triangle\n"
      "mtllib x.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3//1 4\n"
      "g second  # trailing comment\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\ns off\nusemtl m\n";
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(text, &scene, &error, false));
  REQUIRE(scene.faces.size() == 2);
  CHECK(scene.face_names[0] == "first");
  CHECK(scene.face_names[1] == "second");
  CHECK(scene.face_sources[1].line == 15);
  CHECK(scene.faces[1].normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(scene.vertices[scene.loop_indices[scene.loops[1].first]].isApprox(Eigen::Vector3d(0, 0, 1)));
  CHECK(scene.edges.size() == 7);
}

TEST_CASE("obj: l polylines become free segments; free-form geometry is reported") {
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3\ncstype bspline\ncurv 0 1 1 2\n", &scene, &error));
  CHECK(scene.edges.size() == 2);
  REQUIRE(scene.unsupported.size() == 2);
  CHECK(scene.unsupported[1].kind == "curv");
  CHECK(scene.unsupported[1].where.line == 6);
}

TEST_CASE("obj: bad input is an error with file and line") {
  const std::pair<std::string, int> cases[] = {
      {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", 3},            // reference out of range
      {"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 -4\n", 4},  // negative reference out of range
      {"v 0 0 0\nf 1 0 1\n", 2},                     // zero reference
      {"v 0 nan 0\n", 1},                            // NaN
      {"v 0 0\n", 1},                                // truncated vertex
      {"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", 4},   // degenerate (collinear) face
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", 3},              // too few references
      {"\n\nfrobnicate 1 2\n", 3},                   // unknown statement
      {"v 0 0 0\nf 1/x/2 1 1\n", 2},
  };
  for (bool merge : {false, true}) {
    for (const auto& c : cases) {
      SceneData scene;
      LoadError error;
      INFO(c.first);
      CHECK_FALSE(parseObj(c.first, &scene, &error, merge));
      CHECK(error.where.file == "test.obj");
      CHECK(error.where.line == c.second);
    }
  }
}

TEST_CASE("TIN: a tessellated box becomes six quadrilaterals and twelve model edges") {
  const Tin t = tinOf(mapfix::test::tessellatedBoxObj(2, 3, 4, 3));
  REQUIRE(t.triangles.size() == 6 * 18);
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 6);
  for (const mapfix::io::TinPolygon& p : r.polygons) {
    CHECK(p.triangles.size() == 18);
    REQUIRE(p.loops.size() == 1);
    CHECK(p.loops[0].size() == 4);  // the grid's collinear boundary vertices are gone
    CHECK(loopArea(t, p.loops[0], p.normal) > 0);
  }
  // Through the OBJ loader: one face per side, only the box's 12 edges in the line model.
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::tessellatedBoxObj(2, 3, 4, 3), &scene, &error));
  CHECK(scene.faces.size() == 6);
  CHECK(scene.edges.size() == 12);
  for (const mapfix::ModelEdge& e : scene.edges) CHECK(e.faceCount() == 2);
}

TEST_CASE("TIN: an L-shaped building keeps its six-cornered roof") {
  const Tin t = tinOf(mapfix::test::lShapedBuildingObj(12));
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 8);  // roof, floor, six walls
  int six = 0;
  for (const mapfix::io::TinPolygon& p : r.polygons) {
    REQUIRE(p.loops.size() == 1);
    if (p.loops[0].size() == 6) {
      ++six;
      CHECK(std::abs(loopArea(t, p.loops[0], p.normal)) == doctest::Approx(20 * 8 + 8 * 12));
    } else {
      CHECK(p.loops[0].size() == 4);
    }
  }
  CHECK(six == 2);
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::lShapedBuildingObj(12), &scene, &error));
  CHECK(scene.edges.size() == 18);  // 6 roof, 6 floor, 6 vertical corners (one concave)
  int vertical = 0;
  for (const mapfix::ModelEdge& e : scene.edges) vertical += e.direction == mapfix::EdgeDirection::kVertical;
  CHECK(vertical == 6);
}

TEST_CASE("TIN: a plate with a hole has an outline and a hole of opposite orientation") {
  const Tin t = tinOf(mapfix::test::plateWithHoleObj());
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(t.vertices, t.triangles, {});
  REQUIRE(r.polygons.size() == 1);
  const mapfix::io::TinPolygon& p = r.polygons[0];
  REQUIRE(p.loops.size() == 2);
  CHECK(p.loops[0].size() == 4);
  CHECK(p.loops[1].size() == 4);
  CHECK(loopArea(t, p.loops[0], p.normal) == doctest::Approx(9));
  CHECK(loopArea(t, p.loops[1], p.normal) == doctest::Approx(-1));
  SceneData scene;
  LoadError error;
  REQUIRE(parseObj(mapfix::test::plateWithHoleObj(), &scene, &error));
  REQUIRE(scene.faces.size() == 1);
  CHECK(scene.faces[0].loop_count == 2);
  CHECK(scene.triangles.size() == 16);
  CHECK(scene.edges.size() == 8);  // the outline's 4 and the hole's 4
  for (const mapfix::ModelEdge& e : scene.edges) {
    // The face lies on the inward side: towards the plate's material, away from the hole.
    const Eigen::Vector3d mid = 0.5 * (e.p_model[0] + e.p_model[1]) + 0.25 * e.inward[0];
    const bool in_hole = mid.x() > 1 && mid.x() < 2 && mid.y() > 1 && mid.y() < 2;
    const bool outside = mid.x() < 0 || mid.x() > 3 || mid.y() < 0 || mid.y() > 3;
    CHECK_FALSE(in_hole);
    CHECK_FALSE(outside);
  }
}

TEST_CASE("TIN: the angle tolerance decides whether a slight fold is one plane") {
  // Two triangles sharing an edge, folded by 0.5 degrees.
  const double fold = 0.5 * 3.14159265358979 / 180;
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, std::sin(fold)}};
  const std::vector<std::array<std::uint32_t, 3>> tris = {{0, 1, 2}, {1, 3, 2}};
  mapfix::io::TinOptions options;
  options.angle_tolerance_rad = 1.0 * 3.14159265358979 / 180;
  CHECK(mapfix::io::tinToPolygons(v, tris, options).polygons.size() == 1);
  options.angle_tolerance_rad = 0.1 * 3.14159265358979 / 180;
  CHECK(mapfix::io::tinToPolygons(v, tris, options).polygons.size() == 2);
  // Degenerate triangles are counted, not grouped.
  const std::vector<std::array<std::uint32_t, 3>> with_sliver = {{0, 1, 2}, {0, 1, 1}};
  const mapfix::io::TinResult r = mapfix::io::tinToPolygons(v, with_sliver, {});
  CHECK(r.polygons.size() == 1);
  CHECK(r.degenerate_triangles == 1);
}
