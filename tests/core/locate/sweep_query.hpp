#pragma once
// The sweep scene (sweep_scene.hpp) as the localizer sees it: its edges as panorama database lines,
// and its corners as the sweep's query lines.
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix_test.hpp"
#include "sweep_scene.hpp"

namespace mapfix::test {

// An edge as a line of a panorama view whose camera stands at `centre` (z up).
inline DbLine panoramaLine(const SweepEdge& edge, std::uint32_t index, const Eigen::Vector3d& centre) {
  DbLine l{};
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  const Eigen::Vector2d top = viewCoordinates(ViewKind::kPanorama, level_R_model * (edge.top - centre));
  const Eigen::Vector2d bottom = viewCoordinates(ViewKind::kPanorama, level_R_model * (edge.bottom - centre));
  l.top_view[0] = top.x();
  l.top_view[1] = top.y();
  l.bottom_view[0] = bottom.x();
  l.bottom_view[1] = bottom.y();
  for (int i = 0; i < 3; ++i) {
    l.top_model[i] = edge.top[i];
    l.bottom_model[i] = edge.bottom[i];
  }
  l.side = std::uint32_t(edge.side);
  l.edge = index;
  return l;
}

// The sweep's query lines: each edge whose two corners a frame sees, placed by that frame's AHRS
// attitude (as addFrameLines does), into *frame_lines (when given); lines seen twice merged into *out.
// cornerless(f): frame f's lines have no corner ends (cut by the frame or an occluder).
inline void sweepQueryLines(const SweepScene& s, IVector<QueryLine>* out, IVector<QueryLine>* frame_lines,
                            bool (*cornerless)(std::uint32_t) = nullptr) {
  constexpr double kPi = 3.14159265358979323846;
  for (const SweepCorner& top : s.corners) {
    if (!top.top) continue;
    for (const SweepCorner& bottom : s.corners) {
      if (bottom.top || bottom.frame != top.frame || bottom.edge != top.edge) continue;
      const Eigen::Matrix3d level_R_camera = s.frames[top.frame].camera_R_level.transpose();
      QueryLine q;
      q.top_px = top.uv_px;
      q.bottom_px = bottom.uv_px;
      q.top_ray = (level_R_camera * s.camera.unproject(top.uv_px)).normalized();
      q.bottom_ray = (level_R_camera * s.camera.unproject(bottom.uv_px)).normalized();
      q.top_view = viewCoordinates(ViewKind::kPanorama, q.top_ray);
      q.bottom_view = viewCoordinates(ViewKind::kPanorama, q.bottom_ray);
      if (q.bottom_view.x() - q.top_view.x() > kPi) q.bottom_view.x() -= kTwoPi;
      if (q.bottom_view.x() - q.top_view.x() < -kPi) q.bottom_view.x() += kTwoPi;
      q.frame = std::uint16_t(top.frame);
      q.side = s.edges[top.edge].side;
      if (cornerless != nullptr && cornerless(top.frame)) q.corner_ends = 0;
      REQUIRE(out->push_back(q));
    }
  }
  if (frame_lines != nullptr) {
    for (const QueryLine& q : *out) REQUIRE(frame_lines->push_back(q));
  }
  mergeSweepLines(out, 0.05);  // two frames' yaw errors of ~1 deg each put one edge up to ~0.04 rad apart
}

}  // namespace mapfix::test
