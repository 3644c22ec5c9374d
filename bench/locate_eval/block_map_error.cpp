#include "block_map_error.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "block_corners.hpp"
#include "eval.hpp"
#include "mapfix/base/arena.hpp"

namespace mapfix::locate_eval {

namespace {

Eigen::Vector3d centreOf(const Pose& camera_T_model) {
  return -(camera_T_model.rotation.transpose() * camera_T_model.translation);
}

// The control points with their pixels where the true corner of their map corner projects, and the
// building (mesh group) of each.
std::vector<SweepControlPoint> exactPixels(Span<const SweepControlPoint> points, const Camera& camera,
                                           const std::vector<Pose>& truth,
                                           const std::vector<Eigen::Vector3d>& map_vertices,
                                           const std::vector<Eigen::Vector3d>& true_vertices,
                                           const std::vector<std::uint32_t>& vertex_group,
                                           std::vector<std::uint32_t>* building) {
  std::vector<SweepControlPoint> out;
  for (const SweepControlPoint& c : points) {
    double distance = 0.0;
    const int v = nearestVertex(map_vertices, c.p_model, &distance);
    if (v < 0 || distance > 1e-6) continue;
    Eigen::Vector2d uv;
    if (!camera.project(truth[c.frame].apply(true_vertices[std::size_t(v)]), &uv, 0.1)) continue;
    out.push_back(SweepControlPoint{c.p_model, uv, c.frame});
    building->push_back(vertex_group[std::size_t(v)]);
  }
  return out;
}

// Each building's corners moved by one shift: the centre's covariance, sigma^2 sum J J^T over the
// buildings' three axes, J by a 1 cm finite difference of the resection from the same start.
void buildingCovariance(SweepPose* solver, const Camera& camera, std::vector<SweepControlPoint> points,
                        const std::vector<std::uint32_t>& building, Span<const QueryFrame> frames,
                        const Eigen::Matrix3d& level_R_model, const LevelPose& start, const Eigen::Vector3d& centre,
                        double map_sigma_m, MapImpliedError* e) {
  constexpr double kStep = 0.01;
  std::vector<std::uint32_t> groups = building;
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  e->buildings = int(groups.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t g : groups) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<SweepControlPoint> moved = points;
      for (std::size_t i = 0; i < moved.size(); ++i) moved[i].p_model[axis] += building[i] == g ? kStep : 0.0;
      const SweepPoseResult r = solver->solve(camera, Span<const SweepControlPoint>(moved.data(), moved.size()),
                                              frames, level_R_model, start, SweepPoseOptions());
      if (!ok(r.status)) return;
      const Eigen::Vector3d j = (r.pose.centreModel(level_R_model) - centre) / kStep;
      cov += map_sigma_m * map_sigma_m * j * j.transpose();
    }
  }
  e->building_std_m = std::sqrt(cov.trace());
  e->building_std_horizontal_m = std::sqrt(cov(0, 0) + cov(1, 1));
}

}  // namespace

MapImpliedError mapImpliedError(Span<const SweepControlPoint> points, const Camera& camera,
                                Span<const QueryFrame> frames, const Eigen::Matrix3d& level_R_model,
                                const std::vector<Pose>& truth, const std::vector<char>& posed,
                                const std::vector<Eigen::Vector3d>& map_vertices,
                                const std::vector<Eigen::Vector3d>& true_vertices,
                                const std::vector<std::uint32_t>& vertex_group, double map_sigma_m) {
  MapImpliedError e;
  std::vector<std::uint32_t> building;
  const std::vector<SweepControlPoint> exact =
      exactPixels(points, camera, truth, map_vertices, true_vertices, vertex_group, &building);
  e.points = exact.size();
  if (exact.size() < 4) return e;
  std::vector<unsigned char> memory(SweepPose::arenaBytes(frames.size()));
  Arena arena(memory.data(), memory.size());
  SweepPose solver;
  if (!ok(solver.init(frames.size(), &arena))) return e;
  const LevelPose start = truthLevelPose(truth[0], level_R_model, frames[0].camera_R_level);
  const SweepPoseResult r = solver.solve(camera, Span<const SweepControlPoint>(exact.data(), exact.size()), frames,
                                         level_R_model, start, SweepPoseOptions());
  if (!ok(r.status)) return e;
  e.solved = true;
  const Eigen::Vector3d d = r.pose.centreModel(level_R_model) - centreOf(truth[0]);
  e.centre_m = d.norm();
  e.horizontal_m = d.head<2>().norm();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (posed[f]) e.worst_frame_m = std::max(e.worst_frame_m, (centreOf(solver.framePose(f)) - centreOf(truth[f])).norm());
  }
  buildingCovariance(&solver, camera, exact, building, frames, level_R_model, start,
                     r.pose.centreModel(level_R_model), map_sigma_m, &e);
  return e;
}

double centreStd(const Pose& camera_T_model, const Matrix6d& covariance) {
  const Eigen::Matrix3d r = camera_T_model.rotation;
  return std::sqrt((r.transpose() * covariance.topLeftCorner<3, 3>() * r).trace());
}

}  // namespace mapfix::locate_eval
