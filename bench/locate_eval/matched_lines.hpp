#pragma once
// MAPFIX_LOCATE_DEBUG: why a located single frame's matched database lines are not visible at its
// pose (LocalizerConfig::min_matched_visible_share): per unseen line, its view, its model edge,
// its ends in the camera (depth, pixel), and whether they fall in the image.
#include "mapfix/geometry/camera.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/model/scene.hpp"

namespace mapfix::locate_eval {

void debugUnseenMatchedLines(const SceneView& scene, const Camera& camera, const LocateDb& db,
                             const LocateResult& result);

// MAPFIX_LOCATE_DEBUG=2: a located frame's matched lines under its pose and the truth: each query
// end's pixel distance from the model line's image and from its model corner (why a pose is off),
// and the angle of the pose's and the truth's up from the AHRS's.
double tiltFromAhrsDeg(const LocateQuery& query, const Eigen::Matrix3d& level_R_model, const Pose& pose);
void debugControlPoints(const Camera& camera, const LocateDb& db, const LocateQuery& query,
                        const Eigen::Matrix3d& level_R_model, const LocateResult& result, const Pose& truth);

}  // namespace mapfix::locate_eval
