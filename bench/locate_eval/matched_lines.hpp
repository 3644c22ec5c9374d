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

}  // namespace mapfix::locate_eval
