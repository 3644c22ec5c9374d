// View sphere viewpoints (mapfix-db --views sphere): rings of cameras around compact objects only,
// each looking at the object's centre with the whole object in view.
#include <cmath>
#include <string>
#include <vector>

#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

// An L-shaped kiosk (6 vertical edges, 4 x 3 m, 3 m high) and, far off, a 40 m long building.
struct SphereScene {
  std::vector<Eigen::Vector3d> kiosk;
  io::SceneData scene;
  SphereScene() {
    io::SimMesh mesh;
    const std::vector<Eigen::Vector2d> l = {{0, 0}, {4, 0}, {4, 1.5}, {1.5, 1.5}, {1.5, 3}, {0, 3}};
    mesh.addPrism(l, 0.0, 3.0, 0, 0);
    kiosk = mesh.vertices;
    mesh.addBox(Eigen::Vector3d(60, 0, 0), Eigen::Vector3d(100, 12, 15), 0);
    io::SceneBuilder builder;
    for (const Eigen::Vector3d& v : mesh.vertices) (void)builder.addVertex(v);
    io::LoadError error;
    for (const std::vector<std::uint32_t>& loop : mesh.polygons)
      (void)builder.addPolygon(loop, "", {"s", 0}, &error);
    io::SceneOptions options;
    options.up = Eigen::Vector3d::UnitZ();
    scene = builder.finish(options);
  }
};

Pose viewPose(const DbView& v) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = v.camera_T_model[i];
  return Pose::fromMatrix(m);
}

}  // namespace

TEST_CASE("view sphere: rings of views around the compact object only, each showing all of it") {
  SphereScene s;
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics.fx = o.intrinsics.fy = 500;
  o.intrinsics.cx = 319.5;
  o.intrinsics.cy = 239.5;
  o.intrinsics.width = 640;
  o.intrinsics.height = 480;
  o.facade = false;
  o.sphere = true;
  o.sphere_max_extent_m = 10.0;  // the kiosk (4 m) has a sphere, the building (40 m) not
  o.sphere_azimuth_step_deg = 30.0;
  o.sphere_elevations_deg = {0.0, 30.0, 60.0};
  o.min_view_lines = 1;
  io::LocateDbData data;
  std::string error;
  REQUIRE(io::buildLocateDb(s.scene, o, &data, &error));
  CHECK(data.views.size() == 36);  // 12 azimuths x 3 elevations, one object
  const Eigen::Vector3d centre(2.0, 1.5, 1.5);
  const Camera camera(o.intrinsics);
  int elevated = 0;
  for (const DbView& v : data.views) {
    CHECK(v.kind == std::uint32_t(ViewKind::kPerspective));
    CHECK(v.line_count >= 1);
    const Pose p = viewPose(v);
    const Eigen::Vector3d eye = -(p.rotation.transpose() * p.translation);
    CHECK((eye - centre).norm() < 30.0);  // around the kiosk, not the building 60 m away
    elevated += eye.z() > centre.z() + 1.0 ? 1 : 0;
    Eigen::Vector2d uv;
    REQUIRE(camera.project(p.apply(centre), &uv, 1e-6));
    CHECK((uv - Eigen::Vector2d(319.5, 239.5)).norm() < 0.5);  // looks at the centre
    for (const Eigen::Vector3d& k : s.kiosk) {
      REQUIRE(camera.project(p.apply(k), &uv, 1e-6));
      CHECK(uv.x() >= 0.0);
      CHECK(uv.x() <= 639.0);
      CHECK(uv.y() >= 0.0);
      CHECK(uv.y() <= 479.0);
    }
  }
  CHECK(elevated == 24);  // the 30 and 60 degree rings
  // The file holds them like any other views.
  io::LoadedLocateDb db;
  const std::vector<std::uint8_t> bytes = io::serializeLocateDb(data);
  REQUIRE(io::bindLocateDbBytes(bytes, &db, &error));
  CHECK(db.db.views.size() == 36);
}
