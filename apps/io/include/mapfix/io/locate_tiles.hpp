#pragma once
// A tiled localization database (mapfix-db --tile-size): the tiles around a position estimate,
// merged into one database in one buffer, so the localizer queries them as one (docs/LOCALIZATION.md
// section 5). Allocates at load only; the merged database is bound like a single file.
//
//   io::LocateDbSource src;  src.path = "campus";  // campus_n<N>_e<E>.mfxdb, or a directory, or one file
//   src.near_set = true;  src.north_m = 120;  src.east_m = -40;  src.radius_m = 50;
//   io::LoadedLocateDb db;  io::LocateTileReport report;
//   if (!io::loadLocateDbSource(src, &db, &report, &error)) fail(error);
//   std::puts(report.summary().c_str());   // which tiles were loaded, which are missing
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mapfix/io/locate_db.hpp"

namespace mapfix::io {

struct LocateDbSource {
  // One database file, a tile prefix (PREFIX_n<N>_e<E>.mfxdb files), or a directory of one tile set.
  std::string path;
  // The position estimate in the level frame (north, east metres) and the radius around it whose
  // tiles are loaded; without it every tile is loaded. radius_m < 0: half a tile.
  bool near_set = false;
  double north_m = 0.0, east_m = 0.0, radius_m = -1.0;
};

struct LocateTileReport {
  bool tiled = false;
  double tile_size_m = 0.0;
  std::vector<std::string> loaded;  // files
  // Tiles around the estimate with no file (a warning: the edge of the map).
  std::vector<std::string> missing;
  // The tiles around the estimate, loaded or missing (what AutoStart::moveTo compares).
  std::vector<std::pair<std::int32_t, std::int32_t>> around;
  std::size_t views = 0, duplicate_views = 0;  // merged views; views two tiles shared (the margin)
  std::size_t bytes = 0;                       // the merged database
  double load_ms = 0.0;                        // reading, checking and merging (wall clock)
  std::string summary() const;
};

// "N,E" or "N,E,R" (metres) into the source's position estimate; false with *error otherwise.
bool parseLocateNear(const std::string& text, LocateDbSource* source, std::string* error);

// Loads the source into *out: one file as loadLocateDb(); tiles as one merged database. Refuses
// (false, "FILE: reason") a truncated, corrupted or other-version tile, and a tile whose hashing
// parameters, up axis or tile size differ from the first one loaded. No tile found at all, or none
// around the estimate, is an error too; a missing neighbour is only listed in report->missing.
// A set with an index (locate_tile_index.hpp) is listed from it (not from the directory): its
// tiles only, each refused when its size or header CRC is not its row's; a bad index is refused
// by name (not replaced by the file names). Without one: the file names and the first header.
bool loadLocateDbSource(const LocateDbSource& source, LoadedLocateDb* out, LocateTileReport* report,
                        std::string* error);

// The tile files of a prefix or a directory of one tile set, by (north, east) key; false with
// *error when there is none, or when a directory holds several sets.
bool findLocateTiles(const std::string& path,
                     std::map<std::pair<std::int32_t, std::int32_t>, std::string>* tiles, std::string* error);

// Which configuration field (up axis, tile size, hashing parameters) two tiles of one set
// disagree on, or nullptr: such tiles cannot be merged.
const char* locateDbConfigDifference(const LocateDb& a, const LocateDb& b);

// Whether a tile of the set lies within the radius of source's estimate, from the set's index
// when it has one (a bad index: false, named), else from the file names and one header (cheap:
// no tile is read); false with *error otherwise (also for no tile set at all). *refused (when
// given) says whether the set itself was refused (a bad index) rather than holding no tile there.
bool hasLocateTileAround(const LocateDbSource& source, std::string* error, bool* refused = nullptr);

// The views of several databases as one: a view two tiles both hold (within both margins) is kept
// once; the table is rebuilt over all bases. false with *error when their configurations differ
// (names[i] labels dbs[i] in the message).
bool mergeLocateDbs(const std::vector<const LocateDb*>& dbs, const std::vector<std::string>& names,
                    LocateDbData* out, std::size_t* duplicate_views, std::string* error);

}  // namespace mapfix::io
