#include "mapfix/io/locate_scene.hpp"

#include <algorithm>
#include <cstdio>

namespace mapfix::io {

namespace {

double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

std::string point(const double (&p)[3]) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", p[0], p[1], p[2]);
  return buf;
}

// Why line `i` does not fit the scene ("" when it does).
std::string misfit(const LocateDb& db, std::uint32_t i, const SceneView& scene) {
  const DbLine& l = db.lines[i];
  if (l.edge >= scene.edges.size())
    return "its model edge " + std::to_string(l.edge) + " is not in the model (" +
           std::to_string(scene.edges.size()) + " edges: another model, or a file missing)";
  const ModelEdge& e = scene.edges[l.edge];
  const double off =
      std::max(distanceToSegment(Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2]),
                                 e.p_model[0], e.p_model[1]),
               distanceToSegment(Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2]),
                                 e.p_model[0], e.p_model[1]));
  if (off > kSceneFitToleranceM) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g m", off);
    return "its points " + point(l.top_model) + "-" + point(l.bottom_model) + " lie " + buf +
           " off the model's edge " + std::to_string(l.edge) + " (another placement or file order)";
  }
  if (e.direction != EdgeDirection::kVertical)
    return std::string("its model edge is not vertical with the model's up axis (the database's is ") +
           upAxisString(db.up) + ")";
  return "";
}

}  // namespace

bool checkSceneFitsDb(const LocateDb& db, const SceneView& scene, std::string* error) {
  if (db.model_edge_count > 0 && db.model_edge_count != scene.edges.size()) {
    *error =
        "the model is not the one the database was built from (mapfix-db's model files, in its order): it "
        "has " +
        std::to_string(scene.edges.size()) + " edges, the database's model " +
        std::to_string(db.model_edge_count) + " (a file added or missing)";
    return false;
  }
  for (std::uint32_t i = 0; i < db.lines.size(); ++i) {
    const std::string why = misfit(db, i, scene);
    if (why.empty()) continue;
    *error =
        "the model is not the one the database was built from (mapfix-db's model files, in its order, "
        "placement and up axis): database line " +
        std::to_string(i) + " of view " + std::to_string(db.viewOfLine(i)) + ": " + why;
    return false;
  }
  return true;
}

}  // namespace mapfix::io
