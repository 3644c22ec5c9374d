#pragma once
// The model a FrameLocator weighs poses against (FrameLocator::useScene: the edge check) must be the
// one its database was built from (the edge check, the matched lines' visibility recheck), in the same frame:
// a model loaded with another placement, up axis or file order would score every pose against the wrong
// outline. The database keeps, per line, the index of the model edge it came from and the model points it
// shows (DbLine), so the loaded model can be checked against it before it is attached.
//
//   if (io::needsScene(options.localizer) &&
//       (!io::checkSceneFitsDb(db.db, scene.view(), &error) || !locator.useScene(scene.view(), &error)))
//     fail(error);
#include <string>

#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/locate_db.hpp"
#include "mapfix/model/scene.hpp"

namespace mapfix::io {

// Whether the settings ask the model about a pose (useScene): the edge check, the outline share (its
// report, its floor, the outline rival), the located climb, the orbit rival, the matched lines'
// visibility recheck.
inline bool needsScene(const LocalizerConfig& c) {
  return c.edge_check_ratio > 0 || c.report_edge_share || c.report_matched_visibility ||
         c.min_matched_visible_share > 0 || c.min_pose_edge_share > 0 || c.outline_rival_ratio > 0 ||
         c.located_climb_max_turn_rad > 0 || c.orbit_rival_ratio > 0;
}

// The first setting that asks for the model (needsScene), by its LocalizerConfig name, which the
// programs' errors name.
inline const char* sceneKey(const LocalizerConfig& c) {
  if (c.edge_check_ratio > 0) return "edge_check_ratio";
  if (c.min_matched_visible_share > 0) return "min_matched_visible_share";
  if (c.min_pose_edge_share > 0) return "min_pose_edge_share";
  if (c.outline_rival_ratio > 0) return "outline_rival_ratio";
  if (c.located_climb_max_turn_rad > 0) return "located_climb_max_turn_rad";
  if (c.orbit_rival_ratio > 0) return "orbit_rival_ratio";
  return c.report_edge_share ? "report_edge_share" : "report_matched_visibility";
}

// A setting that acts only with another, by their LocalizerConfig names (key nullptr: none): the
// outline climb is a step of the outline rival's comparison, of the located pose's climb test,
// which measures that climb, or of the orbit rival's, whose orbits are compared climbed.
struct UnpairedKey {
  const char* key = nullptr;
  const char* needs = nullptr;
};
inline UnpairedKey unpairedKey(const LocalizerConfig& c) {
  if (c.outline_climb_step_rad > 0 && c.outline_rival_ratio <= 0 && c.located_climb_max_turn_rad <= 0 &&
      c.orbit_rival_ratio <= 0)
    return {"outline_climb_step_rad",
            "outline_rival_ratio or located_climb_max_turn_rad or orbit_rival_ratio"};
  if (c.located_climb_max_turn_rad > 0 && c.outline_climb_step_rad <= 0)
    return {"located_climb_max_turn_rad", "outline_climb_step_rad"};
  if (c.orbit_rival_ratio > 0 && c.outline_climb_step_rad <= 0)
    return {"orbit_rival_ratio", "outline_climb_step_rad"};
  return {};
}

// A database line lies off its model edge by more than this: the model is not the database's.
constexpr double kSceneFitToleranceM = 1e-3;

// True when `scene` has the database's model edge count (when the file knows it: LocateDb::model_edge_count)
// and every database line's model edge exists in `scene`, is vertical there (the database's up
// axis) and holds the line's two model points within kSceneFitToleranceM. False with *error naming
// the first line that does not, and how far off it is.
bool checkSceneFitsDb(const LocateDb& db, const SceneView& scene, std::string* error);

}  // namespace mapfix::io
