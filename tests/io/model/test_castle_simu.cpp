// The Castle-simu check: chateau.cao (with its two load()ed parts) plus cube.cao placed as ViSP's
// own regression test places it, rendered at the ground-truth pose of each of the 40 frames. The
// visible model lines must lie on the edges of ViSP's synthetic images: this proves the .cao
// reading, the placement, the pose convention (cMo = camera_T_model) and the hidden-line test.
#include <cstdio>
#include <fstream>

#include "castle_support.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix_test.hpp"

namespace {

using mapfix::test::vispData;

const char* const kCastle = "mbt-depth/Castle-simu/";
// Sobel magnitude of a 5-grey-level step: the synthetic frames are noise-free, and some model
// edges (the cube's top-front edge, the floor's far side) separate faces of nearly equal shade.
constexpr double kEdgeThreshold = 20.0;

bool castleAvailable() { return std::ifstream(vispData(std::string(kCastle) + "Models/chateau.cao")).good(); }

mapfix::io::SceneData loadCastle() {
  Eigen::Matrix4d cube_placement;
  cube_placement << -1, 0, 0, -0.2, 0, 0, 1, 0.12, 0, 1, 0, -0.15, 0, 0, 0, 1;
  const std::vector<mapfix::io::ModelFile> files = {
      {vispData(std::string(kCastle) + "Models/chateau.cao"), Eigen::Matrix4d::Identity()},
      {vispData(std::string(kCastle) + "Models/cube.cao"), cube_placement}};
  mapfix::io::ModelLoadOptions options;
  options.scene.up = mapfix::upVector(mapfix::UpAxis::kPosY);
  mapfix::io::SceneData scene;
  mapfix::io::LoadError error;
  const bool loaded = mapfix::io::loadModel(files, options, &scene, &error);
  INFO(error.toString());
  REQUIRE(loaded);
  return scene;
}

mapfix::Camera castleCamera() {
  mapfix::Intrinsics k;
  k.fx = k.fy = 700;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return mapfix::Camera(k);
}

std::string framePath(const char* pattern, int index) {
  char name[64];
  std::snprintf(name, sizeof name, pattern, index);
  return vispData(std::string(kCastle) + name);
}

struct FrameScore {
  double sum_px = 0;
  std::size_t samples = 0;
  double mean() const { return samples ? sum_px / double(samples) : 1e9; }
};

// Distance of every visible-segment pixel (away from the image border) to the nearest image edge.
FrameScore scoreFrame(const mapfix::SceneView& scene, mapfix::VisibleLines& lines, int pose_index,
                      int image_index) {
  Eigen::Matrix4d c_m_o;
  mapfix::test::GrayImage image;
  REQUIRE(mapfix::test::readMatrix4(framePath("CameraPose/Camera_%03d.txt", pose_index), &c_m_o));
  REQUIRE(mapfix::test::readPgm(framePath("Images/Image_%04d.pgm", image_index), &image));
  const std::vector<double> dist = mapfix::test::distanceTransform(mapfix::test::edgeMap(image, kEdgeThreshold),
                                                                   image.width, image.height);
  mapfix::FixedVector<mapfix::VisibleSegment, 512> segments;
  REQUIRE(lines.compute(scene, mapfix::Pose::fromMatrix(c_m_o), &segments) == mapfix::Status::kOk);
  FrameScore score;
  for (const mapfix::VisibleSegment& s : segments) {
    const double len = (s.uv[1] - s.uv[0]).norm();
    for (double t = 0; t <= len; t += 1.0) {
      const Eigen::Vector2d p = s.uv[0] + (s.uv[1] - s.uv[0]) * (t / len);
      if (p.x() < 4 || p.y() < 4 || p.x() > image.width - 5 || p.y() > image.height - 5) continue;
      score.sum_px += mapfix::test::sampleBilinear(dist, image.width, image.height, p.x(), p.y());
      ++score.samples;
    }
  }
  return score;
}

}  // namespace

TEST_CASE("Castle-simu: visible model lines lie on the image edges at the ground-truth poses") {
  if (!castleAvailable()) {
    MESSAGE("visp-images-data not installed; skipping");
    return;
  }
  const mapfix::io::SceneData data = loadCastle();
  CHECK(data.unsupported.empty());
  const mapfix::Camera camera = castleCamera();
  mapfix::VisibleLinesConfig config;
  config.up_model = mapfix::upVector(mapfix::UpAxis::kPosY);
  std::vector<unsigned char> memory(mapfix::VisibleLines::arenaBytes(camera.intrinsics(), config));
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::VisibleLines lines;
  REQUIRE(lines.init(camera, config, &arena) == mapfix::Status::kOk);

  // Camera_%03d.txt and Image_%04d.pgm both count from 1 and pair by number.
  FrameScore all;
  double worst = 0;
  for (int i = 1; i <= 40; ++i) {
    const FrameScore f = scoreFrame(data.view(), lines, i, i);
    CHECK(f.samples > 1000);
    all.sum_px += f.sum_px;
    all.samples += f.samples;
    worst = std::max(worst, f.mean());
  }
  MESSAGE("Castle-simu, 40 frames: mean distance " << all.mean() << " px over " << all.samples
                                                   << " line pixels, worst frame " << worst << " px");
  CHECK(all.mean() <= 1.0);
  // Per frame a little looser: the .cao's tower back-left edge leans 3 mm off the rendered one.
  CHECK(worst <= 1.5);

  // The pairing matters: the neighbouring frame's image is far off (the camera moves ~5 px/frame).
  for (int offset : {-1, 1}) {
    FrameScore shifted;
    for (int i = 2; i <= 39; ++i) {
      const FrameScore f = scoreFrame(data.view(), lines, i, i + offset);
      shifted.sum_px += f.sum_px;
      shifted.samples += f.samples;
    }
    MESSAGE("image offset " << offset << ": mean distance " << shifted.mean() << " px");
    CHECK(shifted.mean() > 3 * all.mean());
  }
}
