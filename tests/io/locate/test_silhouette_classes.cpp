// Classes of a panorama view's vertical lines (LocateDbBuildOptions::panorama_silhouettes_both):
// a pillar seen from a corner's side shows one fold (both faces visible) and two silhouettes (one
// face visible, the background behind the other side).
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

// A 1 x 1 x 3 m pillar; the panorama at (0, 0.8, 1.5) sees its x = 2 and y = 0.5 faces.
io::SceneData pillarScene() {
  io::SimMesh mesh;
  mesh.addBox(Eigen::Vector3d(2, -0.5, 0), Eigen::Vector3d(3, 0.5, 3), 0);
  io::SceneBuilder builder;
  for (const Eigen::Vector3d& v : mesh.vertices) (void)builder.addVertex(v);
  io::LoadError error;
  for (const std::vector<std::uint32_t>& loop : mesh.polygons) (void)builder.addPolygon(loop, "", {"p", 0}, &error);
  io::SceneOptions options;
  options.up = Eigen::Vector3d::UnitZ();
  return builder.finish(options);
}

using EdgeKey = std::tuple<std::uint32_t, int, int>;  // view, x and y of the edge in decimetres

// Per view and vertical edge seen, the classes stored.
std::map<EdgeKey, std::set<std::uint32_t>> classesByEdge(bool silhouettes_both, bool grid) {
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics.fx = o.intrinsics.fy = 400;
  o.intrinsics.cx = 319.5;
  o.intrinsics.cy = 239.5;
  o.intrinsics.width = 640;
  o.intrinsics.height = 480;
  o.facade = !grid;
  o.grid = grid;
  o.grid_spacing_m = 0;
  if (grid) o.grid_positions = {Eigen::Vector3d(0, 0.8, 1.5)};
  o.min_view_lines = 1;
  o.panorama_silhouettes_both = silhouettes_both;
  io::LocateDbData data;
  std::string error;
  REQUIRE(io::buildLocateDb(pillarScene(), o, &data, &error));
  std::map<EdgeKey, std::set<std::uint32_t>> out;
  for (std::uint32_t v = 0; v < data.views.size(); ++v) {
    for (std::uint32_t i = 0; i < data.views[v].line_count; ++i) {
      const DbLine& l = data.lines[data.views[v].first_line + i];
      out[EdgeKey{v, int(std::lround(10 * l.top_model[0])), int(std::lround(10 * l.top_model[1]))}].insert(l.side);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("panorama silhouettes: one class by default, both with panorama_silhouettes_both") {
  const auto one = classesByEdge(false, true);
  const auto both = classesByEdge(true, true);
  const EdgeKey fold{0, 20, 5}, near_silhouette{0, 20, -5}, far_silhouette{0, 30, 5}, hidden{0, 30, -5};
  REQUIRE(one.size() == 3);
  CHECK(one.count(hidden) == 0);
  CHECK(one.at(fold).size() == 2);
  CHECK(one.at(near_silhouette).size() == 1);
  CHECK(one.at(far_silhouette).size() == 1);
  // The two silhouettes have their face on opposite sides, so opposite classes.
  CHECK(*one.at(near_silhouette).begin() != *one.at(far_silhouette).begin());
  REQUIRE(both.size() == 3);
  for (const auto& [edge, classes] : both) CHECK(classes.size() == 2);
}

TEST_CASE("panorama silhouettes: perspective (facade) views keep one class") {
  const auto one = classesByEdge(false, false);
  const auto both = classesByEdge(true, false);
  REQUIRE(!one.empty());
  CHECK(one == both);
  bool single = false;
  for (const auto& [edge, classes] : one) single = single || classes.size() == 1;
  CHECK(single);
}
