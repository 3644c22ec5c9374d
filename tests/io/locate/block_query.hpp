#pragma once
// What the database and tile tests share: a synthetic block of buildings and a localization query
// whose lines come from the model at a given pose (the localizer's input without image noise).
#include <string>
#include <vector>

#include "located_run.hpp"

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"
#include "test_scenes.hpp"

namespace mapfix::test {

inline io::SimMesh blockMesh() {
  io::SimMesh mesh;
  mesh.addBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 8, 12), 0);
  mesh.addBox(Eigen::Vector3d(14, 1, 0), Eigen::Vector3d(20, 6, 18), 0);
  mesh.addBox(Eigen::Vector3d(24, -2, 0), Eigen::Vector3d(31, 9, 9), 0);
  mesh.addBox(Eigen::Vector3d(4, -4, 0), Eigen::Vector3d(7, -1, 5), 0);
  return mesh;
}

inline io::SceneData sceneOf(const io::SimMesh& mesh) {
  io::SceneBuilder builder;
  for (const Eigen::Vector3d& v : mesh.vertices) (void)builder.addVertex(v);
  io::LoadError error;
  for (const std::vector<std::uint32_t>& loop : mesh.polygons)
    (void)builder.addPolygon(loop, "", {"block", 0}, &error);
  return finishZUp(&builder);
}

inline io::SceneData blockScene() { return sceneOf(blockMesh()); }

inline Intrinsics blockCamera() { return pinhole640(500); }

// The database of a z-up mesh, seen by blockCamera(), bound from its serialized bytes.
struct MapDb {
  std::vector<std::uint8_t> bytes;
  io::LoadedLocateDb db;
  explicit MapDb(const io::SimMesh& map) {
    io::LocateDbBuildOptions o;
    o.up = UpAxis::kPosZ;
    o.intrinsics = blockCamera();
    io::LocateDbData data;
    std::string error;
    REQUIRE(io::buildLocateDb(sceneOf(map), o, &data, &error));
    bytes = io::serializeLocateDb(data);
    REQUIRE(io::bindLocateDbBytes(bytes, &db, &error));
  }
};

inline std::string summary(const LocatedRun& r) {
  return std::string(r.result.reason) + ", inliers " + std::to_string(r.result.inliers) + "/" +
         std::to_string(r.result.expected) + ", runner-up " + std::to_string(r.result.runner_up);
}

inline Pose viewPose(const LocateDb& db, std::size_t view) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = db.views[view].camera_T_model[r * 4 + c];
  }
  return Pose::fromMatrix(m);
}

// The view with the most lines, moved by (0.3, -0.3, 0.3) m and turned by 2 degrees in pitch and 1 in roll.
inline Pose nearBestView(const LocateDb& db) {
  std::size_t best = 0;
  for (std::size_t v = 0; v < db.views.size(); ++v)
    best = db.views[v].line_count > db.views[best].line_count ? v : best;
  const Pose view = viewPose(db, best);
  const Eigen::Vector3d centre = view.originOfInverse() + Eigen::Vector3d(0.3, -0.3, 0.3);
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(0.035, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  return Pose(turn * view.rotation, -(turn * view.rotation * centre));
}

// A perspective query of the block's vertical model lines seen from `truth` (built in place:
// `query` points into the members).
struct ModelQuery {
  FixedVector<QueryLine, 256> lines;
  QueryFrame frames[1];
  LocateQuery query;

  ModelQuery(const io::SceneData& scene, const Pose& truth) {
    const Intrinsics k = blockCamera();
    const Camera camera(k);
    VisibleLinesConfig vc;
    vc.up_model = Eigen::Vector3d::UnitZ();
    std::vector<unsigned char> memory(VisibleLines::arenaBytes(k, vc));
    Arena arena(memory.data(), memory.size());
    VisibleLines visible;
    REQUIRE(ok(visible.init(camera, vc, &arena)));
    FixedVector<VisibleSegment, 512> segments;
    (void)visible.compute(scene.view(), truth, &segments);
    const Eigen::Matrix3d camera_R_level =
        cameraRLevelHeadingFree(ahrsFromCameraRModel(truth.rotation, UpAxis::kPosZ));
    std::vector<LineFeature> features;
    for (const VisibleSegment& s : segments) {
      if (s.direction != EdgeDirection::kVertical || s.side == LineSide::kNone) continue;
      LineFeature lf;
      const bool first_top = s.uv[0].y() < s.uv[1].y();
      lf.p0 = s.uv[first_top ? 0 : 1];
      lf.p1 = s.uv[first_top ? 1 : 0];
      lf.kind = s.side == LineSide::kRight ? LineFeatureKind::kRightVertical : LineFeatureKind::kLeftVertical;
      features.push_back(lf);
    }
    REQUIRE(ok(addFrameLines(Span<const LineFeature>(features), camera, camera_R_level, 0,
                             ViewKind::kPerspective, 10.0, &lines)));
    frames[0] = QueryFrame{camera_R_level};
    query.kind = ViewKind::kPerspective;
    query.lines = lines.span();
    query.frames = Span<const QueryFrame>(frames, 1);
    query.camera = camera;
  }
};

}  // namespace mapfix::test
