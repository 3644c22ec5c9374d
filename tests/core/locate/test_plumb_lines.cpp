// The plumb-line scan (locate/plumb_lines.hpp): a faint world-vertical wall corner that the Canny
// segments miss is found, with the image's direction rather than the AHRS's, and nothing is
// invented in noise or from a leaning edge.
#include <cmath>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/image/line_features.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/plumb_lines.hpp"
#include "mapfix/locate/vertical_lines.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

Intrinsics roomsIntrinsics() {  // f = 400 px, 640 x 480, as the rooms evaluation
  Intrinsics k;
  k.fx = k.fy = 400;
  k.cx = 319.5, k.cy = 239.5;
  k.width = 640, k.height = 480;
  return k;
}

// Two walls of grey `left` and `left + step` meeting in a world-vertical corner at level azimuth
// `azimuth` (plus `lean` azimuth change per unit of tan-elevation: 0 is plumb), seen by a camera
// with `camera_R_level`; +-`noise` grey levels of deterministic noise on every pixel.
std::vector<std::uint8_t> corner(const Camera& camera, const Eigen::Matrix3d& camera_R_level, double azimuth, int left,
                                 int step, double lean = 0.0, int noise_amplitude = 2) {
  const Intrinsics& k = camera.intrinsics();
  std::vector<std::uint8_t> pixels(std::size_t(k.width * k.height));
  std::uint32_t state = 12345;
  for (int y = 0; y < k.height; ++y) {
    for (int x = 0; x < k.width; ++x) {
      const Eigen::Vector3d ray = camera_R_level.transpose() * camera.unproject(Eigen::Vector2d(x, y));
      const Eigen::Vector2d view = viewCoordinates(ViewKind::kPanorama, ray);
      const double edge = azimuth + lean * view.y();
      state = state * 1664525u + 1013904223u;
      const int noise = int((state >> 16) % std::uint32_t(2 * noise_amplitude + 1)) - noise_amplitude;
      pixels[std::size_t(y * k.width + x)] =
          std::uint8_t(std::remainder(view.x() - edge, kTwoPi) > 0 ? left + step + noise : left + noise);
    }
  }
  return pixels;
}

struct Fixture {
  Camera camera{roomsIntrinsics()};
  std::vector<unsigned char> memory;
  Arena arena;
  LineFeatureExtractor features;
  PlumbLineScanner plumb;
  VerticalLineExtractor vertical;
  std::vector<LineSegment> segment_storage = std::vector<LineSegment>(4096);
  ExternalVector<LineSegment> segments;
  std::vector<QueryLine> line_storage = std::vector<QueryLine>(256);
  ExternalVector<QueryLine> lines;
  Fixture() {
    const LineFeatureConfig feature_config;
    const Intrinsics k = camera.intrinsics();
    memory.assign(LineFeatureExtractor::requiredBytes(feature_config, k.width, k.height) +
                      PlumbLineScanner::arenaBytes(PlumbScanConfig()) +
                      VerticalLineExtractor::arenaBytes(VerticalLineConfig()) + 4096,
                  0);
    arena = Arena(memory.data(), memory.size());
    REQUIRE(ok(features.init(feature_config, k.width, k.height, arena)));
    REQUIRE(ok(plumb.init(PlumbScanConfig(), k, &arena)));
    REQUIRE(ok(vertical.init(VerticalLineConfig(), &arena)));
    segments.bind(Span<LineSegment>(segment_storage.data(), segment_storage.size()));
    lines.bind(Span<QueryLine>(line_storage.data(), line_storage.size()));
  }
  // The frame's vertical lines from its Canny segments, and with `with_plumb` its plumb segments too
  // (as io::FrameLocator joins them); `ahrs` is what the extraction believes.
  void run(const std::vector<std::uint8_t>& pixels, const Eigen::Matrix3d& ahrs, bool with_plumb) {
    const ConstImageU8 image(pixels.data(), camera.intrinsics().width, camera.intrinsics().height);
    REQUIRE(ok(features.extract(image)));
    segments.clear();
    for (const LineSegment& s : features.segments()) REQUIRE(segments.push_back(s));
    if (with_plumb) REQUIRE(ok(plumb.scan(image, camera, ahrs, &segments)));
    lines.clear();
    REQUIRE(ok(vertical.addFrame(Span<const LineSegment>(segments.data(), segments.size()), camera, ahrs, 0,
                                 ViewKind::kPanorama, &lines, features.segments().size())));
  }
  // The longest line (image px) whose mid azimuth is within 0.005 rad of `azimuth`.
  double longestAt(double azimuth) const {
    double longest = 0;
    for (const QueryLine& l : lines) {
      const double mid = 0.5 * (l.top_view.x() + l.bottom_view.x());
      if (std::abs(std::remainder(mid - azimuth, kTwoPi)) < 0.005)
        longest = std::max(longest, (l.bottom_px - l.top_px).norm());
    }
    return longest;
  }
};

// A camera rolled 3 deg and pitched 5 deg down, heading 30 deg; the corner 10 deg right of it.
const Eigen::Matrix3d kTruth = cameraRLevel(RollPitchYaw{3 * kDeg, -5 * kDeg, 30 * kDeg});
constexpr double kCornerAzimuth = 40 * kDeg;

}  // namespace

TEST_CASE("plumb lines: a faint wall corner the Canny segments miss is found") {
  Fixture f;
  // 10 grey levels: Sobel ~40, above Canny's low threshold (30) but never its high one (80).
  const std::vector<std::uint8_t> image = corner(f.camera, kTruth, kCornerAzimuth, 100, 10);
  f.run(image, kTruth, false);
  CHECK(f.longestAt(kCornerAzimuth) == 0.0);  // the old extraction: no line there
  f.run(image, kTruth, true);
  CHECK(f.longestAt(kCornerAzimuth) > 400.0);  // the scan: the corner over most of the frame's height
  // A contrasted corner is found by both, and the scan does not double it (the pieces are joined).
  const std::vector<std::uint8_t> strong = corner(f.camera, kTruth, kCornerAzimuth, 80, 60);
  f.run(strong, kTruth, false);
  const std::size_t without = f.lines.size();
  CHECK(f.longestAt(kCornerAzimuth) > 400.0);
  f.run(strong, kTruth, true);
  CHECK(f.lines.size() == without);
}

TEST_CASE("plumb lines: the segment follows the image, not the AHRS") {
  Fixture f;
  const std::vector<std::uint8_t> image = corner(f.camera, kTruth, kCornerAzimuth, 100, 10);
  // The AHRS 0.5 deg off in roll: the scan's accumulation uses it, the segment must not.
  const Eigen::Matrix3d ahrs = cameraRLevel(RollPitchYaw{3.5 * kDeg, -5 * kDeg, 30 * kDeg});
  const ConstImageU8 view(image.data(), 640, 480);
  f.segments.clear();
  REQUIRE(ok(f.plumb.scan(view, f.camera, ahrs, &f.segments)));
  REQUIRE(f.segments.size() >= 1);
  const LineSegment& s = f.segments[0];
  // The true corner's image direction at the segment's centre: toward the true vanishing point.
  Eigen::Matrix3d k;
  k << 400, 0, 319.5, 0, 400, 239.5, 0, 0, 1;
  const Eigen::Vector3d vp = k * (kTruth * Eigen::Vector3d(0, 0, 1));
  const Eigen::Vector2d truth_dir = (vp.head<2>() / vp.z() - s.centroid).normalized();
  const Eigen::Vector3d vp_ahrs = k * (ahrs * Eigen::Vector3d(0, 0, 1));
  const Eigen::Vector2d ahrs_dir = (vp_ahrs.head<2>() / vp_ahrs.z() - s.centroid).normalized();
  const double to_truth = std::acos(std::min(1.0, std::abs(s.direction.dot(truth_dir)))) / kDeg;
  const double to_ahrs = std::acos(std::min(1.0, std::abs(s.direction.dot(ahrs_dir)))) / kDeg;
  CHECK(s.length() > 150.0);
  CHECK(to_truth < 0.15);
  CHECK(to_ahrs > 0.3);
}

TEST_CASE("plumb lines: nothing from noise or from an edge that leans in the world") {
  Fixture f;
  // Sensor-like noise of +-4 grey levels (central differences up to 16, over the scan's step of 6).
  const std::vector<std::uint8_t> noise = corner(f.camera, kTruth, kCornerAzimuth, 100, 0, 0.0, 4);
  f.segments.clear();
  REQUIRE(ok(f.plumb.scan(ConstImageU8(noise.data(), 640, 480), f.camera, kTruth, &f.segments)));
  CHECK(f.segments.size() == 0);
  // 5 deg of lean (0.087 per unit of tan-elevation): the vertical-line extractor's lean test
  // refuses whatever the scan gives.
  const std::vector<std::uint8_t> leaning = corner(f.camera, kTruth, kCornerAzimuth, 100, 10, 0.087);
  f.run(leaning, kTruth, true);
  CHECK(f.longestAt(kCornerAzimuth) == 0.0);
}

TEST_CASE("plumb lines: no allocation per frame") {
  Fixture f;
  const std::vector<std::uint8_t> image = corner(f.camera, kTruth, kCornerAzimuth, 100, 10);
  const ConstImageU8 view(image.data(), 640, 480);
  f.segments.clear();
  REQUIRE(ok(f.plumb.scan(view, f.camera, kTruth, &f.segments)));  // warm-up
  f.segments.clear();
  std::size_t allocations = 0;
  Status status = Status::kOk;
  {
    test::AllocationScope scope;
    status = f.plumb.scan(view, f.camera, kTruth, &f.segments);
    allocations = scope.count();
  }
  CHECK(ok(status));
  CHECK(f.segments.size() >= 1);
  CHECK(allocations == 0);
}
