#pragma once
// Wavefront OBJ output of a simulator mesh: `v x y z` lines (metres, full precision), one `g`
// group per block (building, room, tree) and its planar polygons as `f` lines with 1-based indices,
// counter-clockwise seen from outside, so a loader gets the faces back, not only triangles.
#include <string>

#include "mapfix/io/sim_scene.hpp"

namespace mapfix::io {

std::string formatObj(const SimMesh& mesh, const std::string& comment);
// False with a message when the file cannot be written.
bool writeObj(const std::string& path, const SimMesh& mesh, const std::string& comment, std::string* error);

}  // namespace mapfix::io
