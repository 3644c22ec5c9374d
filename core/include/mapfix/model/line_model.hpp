#pragma once
// The line model: which model edges an image can show, and what kind of line each one is.
// Loaders (apps/io) find the edges (between non-coplanar faces, and face outlines); this file
// classifies them against the model's up axis, given by the caller because models come z-up,
// y-up (ViSP's Castle-simu) or NED (seed eq. 2.3-2.4).
//
// Vertical edges become Left or Right Vertical Line Features and their end points Top/Bottom
// Left/Right corners (seed 6.3, 7.2.1.2); horizontal edges Top or Bottom Horizontal Lines.
#include <Eigen/Core>

#include "mapfix/model/scene.hpp"

namespace mapfix {

struct LineClassConfig {
  // An edge within this angle of the up axis is vertical, within it of the horizontal plane
  // horizontal, otherwise oblique. Real building models lean by a degree or two.
  double tolerance_rad = 0.0872664626;  // 5 degrees
};

EdgeDirection classifyDirection(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& up,
                                const LineClassConfig& config);

// The side of a line its face lies on, seen from outside the face (looking along -normal with
// the up axis up): kLeft/kRight for vertical edges, kTop/kBottom for horizontal ones.
LineSide faceSide(EdgeDirection direction, const Eigen::Vector3d& inward, const Eigen::Vector3d& normal,
                  const Eigen::Vector3d& up);

// Both faces' sides merged: equal sides stay, different ones are kMixed, no face is kNone.
LineSide mergeSides(LineSide a, LineSide b);

// Fills direction, side and corners of an edge whose end points, faces, normals and inward
// directions are set; swaps the end points of a vertical edge so that p_model[0] is the top.
void classifyEdge(ModelEdge* edge, const Eigen::Vector3d& up, const LineClassConfig& config);

// The corners at the top and bottom of a vertical line of the given side.
ModelCorner topCorner(LineSide side);
ModelCorner bottomCorner(LineSide side);

}  // namespace mapfix
