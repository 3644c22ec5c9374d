// mapfix-locate --overlay DIR: one PNG per frame, the image's size, the located frames' model lines
// in green where the located pose projects them, the rejected ones without green but with their
// hypothesis (yellow) and its rival (cyan); an unusable DIR refused before any frame.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace mapfix {
namespace {

using test::exe;
using test::run;

bool isGreen(const io::Image& im, int x, int y) {
  return im.at(x, y, 1) > 200 && im.at(x, y, 0) < 80 && im.at(x, y, 2) < 80;  // OverlayCanvas's kFound
}

bool isYellow(const io::Image& im, int x, int y) {
  return im.at(x, y, 0) > 200 && im.at(x, y, 1) > 200 && im.at(x, y, 2) < 80;
}

bool isCyan(const io::Image& im, int x, int y) {  // the runner-up's lines
  return im.at(x, y, 0) < 40 && im.at(x, y, 1) > 200 && im.at(x, y, 2) > 200;
}

// Pixels of colour `is` inside the 4-pixel status border.
template <typename Is>
int countInside(const io::Image& im, Is is) {
  int n = 0;
  for (int y = 4; y < im.height - 4; ++y)
    for (int x = 4; x < im.width - 4; ++x) n += is(im, x, y) ? 1 : 0;
  return n;
}

bool greenNear(const io::Image& im, const Eigen::Vector2d& p) {
  const int cx = int(std::lround(p.x())), cy = int(std::lround(p.y()));
  for (int y = cy - 1; y <= cy + 1; ++y)
    for (int x = cx - 1; x <= cx + 1; ++x)
      if (x >= 0 && y >= 0 && x < im.width && y < im.height && isGreen(im, x, y)) return true;
  return false;
}

// The database's model lines whose middle the pose projects inside the image, one per model edge,
// and how many of them the overlay drew green there.
void countGreenMidpoints(const LocateDb& db, const Pose& pose, const io::Image& im, int* inside, int* green) {
  Intrinsics k;
  std::string error;
  REQUIRE(io::parseIntrinsics("700,700,320,240", &k, &error));
  k.width = im.width;
  k.height = im.height;
  const Camera camera(k);
  std::vector<std::uint32_t> edges;
  *inside = *green = 0;
  for (const DbLine& l : db.lines) {
    if (std::find(edges.begin(), edges.end(), l.edge) != edges.end()) continue;
    Eigen::Vector2d a, b;
    if (!camera.project(pose.apply(Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2])), &a) ||
        !camera.project(pose.apply(Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2])), &b))
      continue;
    const Eigen::Vector2d mid = 0.5 * (a + b);
    if (mid.x() < 8 || mid.y() < 8 || mid.x() >= 632 || mid.y() >= 472) continue;
    edges.push_back(l.edge);
    ++*inside;
    *green += greenNear(im, mid) ? 1 : 0;
  }
}

}  // namespace

TEST_CASE("mapfix-locate --overlay: a PNG per frame, the located model lines green where the pose puts them") {
  REQUIRE_MESSAGE(::access(exe("mapfix-db").c_str(), X_OK) == 0, "build mapfix-db and mapfix-locate first");
  test::TempDir dir;
  std::string out, error;
  test::CastleTower tower;
  REQUIRE_MESSAGE(test::castleTower(dir.path, &tower, &out), out);
  io::LoadedLocateDb loaded;
  REQUIRE(io::loadLocateDb(tower.db, &loaded, &error));
  // Without a compass every tower frame is refused as ambiguous, with a 60-degree one every one is
  // located (the --heading-window test).
  for (const char* window : {"60", "0"}) {
    const std::string pictures = dir.path + "/overlay_" + window;  // made by mapfix-locate
    out.clear();
    INFO(out);
    REQUIRE(run(tower.locate + " --heading-window " + window + " --overlay " + pictures, &out) == 0);
    const std::vector<test::PoseRow> rows = test::readPoseRows(tower.csv);
    REQUIRE(rows.size() == 4);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(pictures)) files += entry.is_regular_file() ? 1 : 0;
    CHECK(files == rows.size());
    for (const test::PoseRow& row : rows) {
      char name[32];
      std::snprintf(name, sizeof name, "/overlay_%04d.png", row.frame);
      io::Image im;
      INFO("window " << window << ", frame " << row.frame << ": " << row.status);
      REQUIRE(io::readImage(pictures + name, &im, &error));
      CHECK(im.width == 640);
      CHECK(im.height == 480);
      REQUIRE(im.channels == 3);
      CHECK(isGreen(im, 1, 1) == (row.status == "located"));  // the status border
      if (row.status != "located") {
        CHECK(countInside(im, isGreen) == 0);
        CHECK(isYellow(im, 1, 1));  // refused as ambiguous: it had a hypothesis
        CHECK(countInside(im, isYellow) > 200);
        CHECK(countInside(im, isCyan) > 100);  // the rival that made it ambiguous
        continue;
      }
      CHECK(countInside(im, isGreen) > 300);
      int inside = 0, green = 0;
      countGreenMidpoints(loaded.db, row.camera_T_model, im, &inside, &green);
      CHECK(green >= 5);  // --min-lines 5: at least that many found model lines
      CHECK(green <= inside);
    }
  }
  // An unusable directory (under a file) is refused before any frame: no CSV written.
  out.clear();
  const std::string never = dir.path + "/never.csv";
  std::string refused = tower.locate;
  refused.replace(refused.find(tower.csv), tower.csv.size(), never);
  CHECK(run(refused + " --overlay " + tower.db + "/pictures", &out) == 1);
  CHECK(out.find("--overlay") != std::string::npos);
  CHECK(!std::filesystem::exists(never));
}

}  // namespace mapfix
