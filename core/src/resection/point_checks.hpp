#pragma once
// Private to the point resections (p2p.cpp, p2p_float.cpp): input checks on point observations.
#include <Eigen/Core>

#include "lm_solver.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/resection/p2p.hpp"

namespace mapfix::resection_detail {

// Collinear (and, for the interior orientation, coplanar) model points are degenerate.
inline Degeneracy pointSpread(Span<const PointObservation> points, bool need_depth) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const PointObservation& ob : points) mean += ob.p_model;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const PointObservation& ob : points)
    scatter.noalias() += (ob.p_model - mean) * (ob.p_model - mean).transpose();
  return classifySpread(scatter, need_depth);
}

inline bool validPoints(Span<const PointObservation> points) {
  for (const PointObservation& ob : points) {
    if (!ob.p_model.allFinite() || !ob.uv_px.allFinite() || !validSigma(ob.sigma_px)) return false;
  }
  return true;
}

}  // namespace mapfix::resection_detail
