// mapfix-db: the localization database of a model (docs/LOCALIZATION.md).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_tile_index.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace {

using namespace mapfix;

const char* kUsage =
    "usage: mapfix-db --model FILE [--place 4x4FILE] [--model FILE ...] --up AXIS --intrinsics "
    "fx,fy,cx,cy[,...]\n"
    "                 [--size WxH] [--views facade|grid|sphere|facade,grid,...] [--grid-spacing M] "
    "[--grid-height M]\n"
    "                 [--facade-bins from-zero|on-axes]\n"
    "                 [--sphere-extent M] [--sphere-step DEG] [--tile-size M [--tile N,E]]\n"
    "                 [--tile-margin M] [--map-sigma M] [--threads N] [--quiet] --out DB\n"
    "  --map-sigma M: the model's error in metres, stored in the file: the localizer puts it in the\n"
    "  located poses' covariance (default 0: unknown, the resection's own covariance).\n"
    "  --facade-bins on-axes: the facade views' wall-direction bins centred on multiples of 10 deg\n"
    "  and refined to the walls' mean direction, so a map off by a little does not turn the views;\n"
    "  from-zero (default): bins from 0 deg, as every figure in docs/LOCALIZATION.md was measured.\n"
    "  --views sphere: rings of views around every object at most --sphere-extent M (30) across, every\n"
    "  --sphere-step DEG (30) of azimuth at 0, 30 and 60 degrees of elevation.\n"
    "  --tile-size M alone writes every tile that holds a viewpoint as DB_n<N>_e<E>.mfxdb (north, east\n"
    "  index of M-metre squares of the level frame); with --tile only that one to DB. --tile-margin M\n"
    "  keeps the views within M metres outside a tile's square in that tile too, so a position near a\n"
    "  tile's edge finds the views across it with one tile loaded (default 0). A tile none of whose\n"
    "  viewpoints sees enough vertical lines is not written (a board treats it as missing, as at the\n"
    "  map's edge); that is not an error unless no tile is written at all. Beside the tiles it writes\n"
    "  DB.mfxtiles, the set's index (each tile's key, size, CRC and counts): a board's start-up reads it\n"
    "  instead of every tile. It lists this run's tiles: an older tile of the same DB is not loaded.\n"
    "usage: mapfix-db --index-tiles DB   (the index of a set written before indexes: reads its tiles)\n";

struct Options {
  std::vector<io::ModelFile> models;
  io::LocateDbBuildOptions build;
  bool up_set = false, intrinsics_set = false, all_tiles = false, quiet = false;
  std::string out;
};

bool parse(int argc, char** argv, Options* o, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") return false;
    if (k == "--quiet") {
      o->quiet = true;
      continue;
    }
    if (i + 1 >= argc) {
      *error = k + " needs a value";
      return false;
    }
    const std::string v = argv[++i];
    if (k == "--model") {
      o->models.push_back(io::ModelFile{v, Eigen::Matrix4d::Identity()});
    } else if (k == "--place") {
      Pose placement;
      if (o->models.empty())
        *error = "--place must follow the --model it places";
      else if (io::loadInitPose(v, &placement, error))
        o->models.back().model_T_file = placement.matrix();
      if (!error->empty()) return false;
    } else if (k == "--up") {
      const Result<UpAxis> up = parseUpAxis(v.c_str());
      if (!up) {
        *error = "--up wants one of +x -x +y -y +z -z";
        return false;
      }
      o->build.up = *up;
      o->up_set = true;
    } else if (k == "--intrinsics") {
      if (!io::parseIntrinsics(v, &o->build.intrinsics, error)) return false;
      o->intrinsics_set = true;
    } else if (k == "--size") {
      if (std::sscanf(v.c_str(), "%dx%d", &o->build.intrinsics.width, &o->build.intrinsics.height) != 2) {
        *error = "--size wants WxH";
        return false;
      }
    } else if (k == "--views") {
      o->build.facade = v.find("facade") != std::string::npos;
      o->build.grid = v.find("grid") != std::string::npos;
      o->build.sphere = v.find("sphere") != std::string::npos;
    } else if (k == "--facade-bins") {
      if (v != "from-zero" && v != "on-axes") {
        *error = "--facade-bins wants from-zero or on-axes";
        return false;
      }
      o->build.facade_bins_on_axes = v == "on-axes";
    } else if (k == "--sphere-extent") {
      o->build.sphere_max_extent_m = std::atof(v.c_str());
    } else if (k == "--sphere-step") {
      o->build.sphere_azimuth_step_deg = std::atof(v.c_str());
    } else if (k == "--grid-spacing") {
      o->build.grid_spacing_m = std::atof(v.c_str());
    } else if (k == "--grid-height") {
      o->build.grid_height_m = std::atof(v.c_str());
    } else if (k == "--tile-size") {
      o->build.tile_size_m = std::atof(v.c_str());
      o->all_tiles = true;
    } else if (k == "--tile") {
      if (std::sscanf(v.c_str(), "%d,%d", &o->build.tile_north, &o->build.tile_east) != 2) {
        *error = "--tile wants N,E";
        return false;
      }
      o->all_tiles = false;
    } else if (k == "--tile-margin") {
      o->build.tile_margin_m = std::atof(v.c_str());
      if (!(o->build.tile_margin_m >= 0)) {
        *error = "--tile-margin wants metres >= 0";
        return false;
      }
    } else if (k == "--map-sigma") {
      o->build.map_sigma_m = std::atof(v.c_str());
      if (!(o->build.map_sigma_m >= 0 && o->build.map_sigma_m <= 1000)) {
        *error = "--map-sigma wants metres in [0, 1000]";
        return false;
      }
    } else if (k == "--threads") {
      o->build.threads = std::atoi(v.c_str());
    } else if (k == "--out") {
      o->out = v;
    } else {
      *error = "unknown option " + k;
      return false;
    }
  }
  if (o->models.empty() || !o->up_set || !o->intrinsics_set || o->out.empty()) {
    *error = "--model, --up, --intrinsics and --out are required";
    return false;
  }
  if (o->build.intrinsics.width == 0) {
    o->build.intrinsics.width = int(2 * o->build.intrinsics.cx + 1);
    o->build.intrinsics.height = int(2 * o->build.intrinsics.cy + 1);
  }
  return true;
}

enum class Built { kWritten, kNoView, kFailed };

// kNoView: no viewpoint of this tile sees enough vertical lines (open ground); with skip_empty no
// file is written and that is not an error: a board treats the tile as missing, as at the map's edge.
Built buildOne(const io::SceneData& scene, io::LocateDbBuildOptions build, const std::string& path,
               bool quiet, bool skip_empty) {
  const bool tty = !quiet && isatty(2);
  build.progress = [tty, &path](std::size_t done, std::size_t total) {
    if (tty) std::fprintf(stderr, "\rmapfix-db: %s: view %zu/%zu", path.c_str(), done, total);
  };
  io::LocateDbData data;
  std::string error;
  bool no_view = false;
  const bool built = io::buildLocateDb(scene, build, &data, &error, &no_view);
  if (tty) std::fprintf(stderr, "\n");
  if (!built && no_view && skip_empty) {
    std::printf("mapfix-db: %s: not written: %s\n", path.c_str(), error.c_str());
    return Built::kNoView;
  }
  if (!built || !io::writeLocateDb(path, data, &error)) {
    std::fprintf(stderr, "mapfix-db: %s: %s\n", path.c_str(), error.c_str());
    return Built::kFailed;
  }
  const std::size_t bytes = io::serializeLocateDb(data).size();
  std::printf("mapfix-db: %s: %zu views, %zu lines, %zu bases, %zu entries, %zu series, %.2f MB\n",
              path.c_str(), data.views.size(), data.lines.size(), data.bases.size(), data.entries.size(),
              data.series.size() / (2 * data.hash.enhanced_bins), double(bytes) / 1e6);
  return Built::kWritten;
}

using TileFiles = std::map<std::pair<std::int32_t, std::int32_t>, std::string>;

// DB.mfxtiles for these tiles (read back from disk: the index holds what a board will read).
int writeIndex(const std::string& stem, const TileFiles& files) {
  io::LocateTileIndex index;
  std::string error;
  const std::string path = io::locateTileIndexPath(stem);
  if (!io::indexLocateTiles(files, &index, &error) || !io::writeLocateTileIndex(path, index, &error)) {
    std::fprintf(stderr, "mapfix-db: %s: %s\n", path.c_str(), error.c_str());
    return 1;
  }
  std::printf("mapfix-db: %s: index of %zu tiles\n", path.c_str(), index.rows.size());
  return 0;
}

int indexExisting(const std::string& stem) {
  TileFiles files;
  std::string error;
  if (!io::findLocateTiles(stem, &files, &error))
    return std::fprintf(stderr, "mapfix-db: %s\n", error.c_str()), 1;
  return writeIndex(stem, files);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--index-tiles") return indexExisting(argv[2]);
  Options o;
  std::string error;
  if (!parse(argc, argv, &o, &error)) {
    if (!error.empty()) std::fprintf(stderr, "mapfix-db: %s\n", error.c_str());
    std::fprintf(stderr, "%s", kUsage);
    return error.empty() ? 0 : 2;
  }
  io::ModelLoadOptions load;
  load.scene.up = upVector(o.build.up);
  io::SceneData scene;
  io::LoadError le;
  if (!io::loadModel(o.models, load, &scene, &le)) {
    std::fprintf(stderr, "mapfix-db: model: %s\n", le.toString().c_str());
    return 1;
  }
  if (!o.all_tiles)
    return buildOne(scene, o.build, o.out, o.quiet, o.build.tile_size_m > 0) == Built::kFailed ? 1 : 0;
  // Every tile that holds a viewpoint, each its own file (viewpoints stand outside the buildings,
  // so the model's own extent is not enough).
  int failures = 0;
  TileFiles written;
  for (const auto& [n, e] : io::locateDbTiles(scene, o.build)) {
    io::LocateDbBuildOptions tile = o.build;
    tile.tile_north = n;
    tile.tile_east = e;
    const std::string path = io::locateTilePath(o.out, n, e);
    const Built b = buildOne(scene, tile, path, o.quiet, true);
    failures += b == Built::kFailed;
    if (b == Built::kWritten) written[{n, e}] = path;
  }
  if (written.empty() && failures == 0) {
    std::fprintf(stderr, "mapfix-db: no tile has a view that shows enough vertical lines\n");
    return 1;
  }
  if (failures != 0) return 1;  // no index for a set with tiles missing by failure
  return writeIndex(o.out, written);
}
