#pragma once
// The vertical a located pose is turned about to make its orbit rivals (LocalizerConfig::
// orbit_rival_ratio). A scene that repeats itself under a turn (a square tower turned by 90 or 180
// degrees) maps its corners onto each other about its own centre; the mean of the matched lines
// is that centre only when they are all of its corners. On Castle-simu's on-axes views frame 33
// matches three of the tower's four corners, its mean 3 cm off the centre, and the orbits about it
// miss the truth by too much for the climb to reach it (docs/LOCALIZATION.md section 7, session 21).
#include <Eigen/Core>

#include "mapfix/base/span.hpp"

namespace mapfix {

// The most matched lines and model lines a pivot search weighs; further ones are left out (a pose
// resting on more than 16 lines is not the few-line pose the orbits are there for).
constexpr int kOrbitPivotMaxLines = 16;
constexpr int kOrbitPivotMaxTargets = 48;

// The point about which turning the matched lines' positions (`points`: their middles in the model
// frame, seen from above along `up`, a unit vector) by `angle_rad` lands the most of them on model
// lines (`targets`: the middles of the model's vertical lines around them, the matched ones among
// them), each within a tenth of the points' spread: true with *pivot (its height the points' mean
// height) when at least two land so, false otherwise (no turn of the scene repeats what was
// matched). The proposals: each point turned onto each target. The model lines, not only the
// matched ones, choose among them: three corners of a square also turn onto each other by 180 deg
// about the middle of a side, but only about the square's centre does the third land on the fourth
// corner. Points or targets closer than the tolerance count once (a model edge seen in two views).
// No allocation.
bool symmetryPivot(Span<const Eigen::Vector3d> points, Span<const Eigen::Vector3d> targets,
                   const Eigen::Vector3d& up, double angle_rad, Eigen::Vector3d* pivot);

}  // namespace mapfix
