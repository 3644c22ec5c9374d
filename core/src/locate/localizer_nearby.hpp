#pragma once
// Localizer::forEachNearbyLine (internal to core/src/locate): the model lines a hypothesis is
// checked against, shared by the consistency test and the guided matches.
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/localizer.hpp"

namespace mapfix {

// The hypothesis view's lines, then (verify_radius_m > 0) those of the views around the hypothesis,
// each model edge once (a fold's Left and Right apart), those with both ends in front under `pose`:
// visit(line index in LocateDb::lines, line, top and bottom in the query's level frame).
template <typename Visit>
void Localizer::forEachNearbyLine(const LocateQuery& query, std::uint32_t view, const LevelPose& pose,
                                  Visit visit) {
  if (++edge_stamp_ == 0) {
    for (std::uint32_t& s : edge_stamps_) s = 0;
    edge_stamp_ = 1;
  }
  const Eigen::Vector3d centre = pose.centreModel(level_R_model_);
  const double radius_m = verifyRadius(query.kind);
  for (std::uint32_t k = 0; k < db_.views.size(); ++k) {
    const std::uint32_t w = k == 0 ? view : (k == view ? 0 : k);
    if (w != view && !(radius_m > 0 && (view_centres_[w] - centre).norm() < radius_m)) continue;
    const DbView& v = db_.views[w];
    for (std::uint32_t i = v.first_line; i < v.first_line + v.line_count; ++i) {
      const DbLine& ml = db_.lines[i];
      std::uint32_t& stamp = edge_stamps_[std::size_t(ml.edge) * 2 + (ml.side & 1u)];
      if (stamp == edge_stamp_) continue;
      stamp = edge_stamp_;
      const Eigen::Vector3d top =
          pose.toQuery(level_R_model_, Eigen::Vector3d(ml.top_model[0], ml.top_model[1], ml.top_model[2]));
      const Eigen::Vector3d bottom = pose.toQuery(
          level_R_model_, Eigen::Vector3d(ml.bottom_model[0], ml.bottom_model[1], ml.bottom_model[2]));
      if (!inFront(query.kind, top) || !inFront(query.kind, bottom)) continue;
      visit(i, ml, top, bottom);
    }
  }
}

}  // namespace mapfix
