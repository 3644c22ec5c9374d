#pragma once
// A tile set (mapfix-db --tile-size) followed by a moving position estimate without heap
// allocation after init(): every buffer is sized there for the largest merged set the radius can
// need, the tiles around a new estimate are read (POSIX read, no stdio) and merged into the spare
// buffer while the active one stays in use, and swap() makes the spare active. What io::AutoStart
// uses on a tile set with a position estimate (docs/LOCALIZATION.md section 3).
//
//   io::TileReloader tiles;
//   tiles.init("castle", 0.25, localizer_config, &error);   // reads and checks every tile once
//   tiles.load(north_m, east_m, &error);  tiles.swap();      // tiles.active() is the merged set
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/locate/localizer.hpp"

namespace mapfix::io {

class TileReloader {
 public:
  // A set with an index (locate_tile_index.hpp, written by mapfix-db): reads only the index (a
  // corrupted or other-version index is refused, named); the tiles are checked when loaded.
  // Without one (an old set): reads and checks every tile of the set once (a corrupted tile, or
  // one of other hashing parameters, is refused here, at start-up, not at a reload in flight).
  // Then sizes the read buffer, both merged buffers and the merge's scratch for the largest
  // window of tiles within radius_m (< 0: half a tile) of any position. `localizer` is the
  // configuration the merged sets will be queried with: localizerBytes() bounds
  // Localizer::arenaBytes for them.
  bool init(const std::string& path, double radius_m, const LocalizerConfig& localizer, std::string* error);
  // Reads the tiles around the estimate into the spare buffer, merged (one tile: as it is), and
  // binds it; the active set is untouched. No heap allocation (but *error on a failure). Refused:
  // no tile within the radius, a tile that fails its own check, one that differs from what init()
  // saw (the index's row, or the tile as init() read it: size, CRC, counts).
  bool load(double north_m, double east_m, std::string* error);
  // The set load() prepared becomes the active one (the previous active buffer is the next spare).
  void swap();
  const LocateDb& active() const { return side_[active_].db; }
  const LocateDb& spare() const { return side_[1 - active_].db; }
  // The window of the active set, and the one an estimate would need (at most the window edge
  // init() sized per axis).
  TileWindow activeWindow() const { return side_[active_].window; }
  std::size_t activeBytes() const { return side_[active_].bytes; }
  // The active set's file image (what mapfix-db would write for the merged set).
  Span<const std::uint8_t> activeImage() const {
    return Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(side_[active_].storage.data()),
                                    side_[active_].bytes);
  }
  double activeLoadMs() const { return side_[active_].load_ms; }
  TileWindow windowAround(double north_m, double east_m) const;
  // The active set as a report (allocates: strings; call it to print, not on the frame path).
  LocateTileReport report() const;
  double tileSizeM() const { return tile_size_m_; }
  double radiusM() const { return radius_m_; }
  // What init() sized: bytes of one merged buffer, of the read buffer, and the localizer arena
  // bound (the sum of Localizer::arenaBytes over the tiles of the largest window).
  std::size_t mergedCapacityBytes() const { return merged_capacity_; }
  std::size_t readCapacityBytes() const { return read_storage_.size() * 8; }
  std::size_t localizerBytes() const { return localizer_bytes_; }
  double initMs() const { return init_ms_; }
  // The files init() read: the index alone, or every tile (an old set); for tests and logs.
  const std::vector<std::string>& initFilesRead() const { return init_files_; }
  bool indexed() const { return indexed_; }
  // "buffers for up to W x W tiles: 2 x M MB merged, R MB read, L MB localizer; N tiles checked in
  // T ms" (or "N tiles from the index in T ms").
  std::string sizing() const;

 private:
  struct Tile {
    std::int32_t north = 0, east = 0;
    std::string path;
    std::size_t bytes = 0;  // the file, as init() read it or the index says
    std::uint32_t views = 0, bases = 0;
    std::uint32_t payload_crc32 = 0;  // its header's, as init() saw it
  };
  struct Side {
    std::vector<std::uint64_t> storage;
    LocateDb db;
    TileWindow window;
    std::vector<std::uint32_t> loaded;  // indices into tiles_, in window order (capacity reserved at init)
    std::size_t bytes = 0, views = 0, duplicate_views = 0;
    double load_ms = 0.0;
  };
  // init()'s two sources of tiles_ and of each tile's Localizer::arenaBytes.
  bool readEveryTile(const LocalizerConfig& localizer, std::vector<std::size_t>* arena, std::string* error);
  bool readIndex(const std::string& index_path, const std::string& stem, const LocalizerConfig& localizer,
                 std::vector<std::size_t>* arena, std::string* error);
  void sizeForWindows(const std::vector<std::size_t>& arena);
  const Tile* find(std::int32_t north, std::int32_t east) const;
  // Reads the tile into buffer (capacity bytes, 8-byte aligned) and binds it as *db.
  bool readTile(const Tile& tile, std::uint64_t* buffer, std::size_t capacity, LocateDb* db,
                std::string* error);
  // The first count read tiles merged into side's storage, bound as side->db.
  bool mergeInto(std::size_t count, Side* side, std::string* error);
  bool countKept(std::size_t count, Side* side, LocateDbCounts* c, std::string* error);
  void mergeTable(std::size_t count, std::uint32_t keys, std::uint32_t* offsets,
                  std::uint32_t* entries) const;
  void sizeFor(std::size_t window_tiles, std::size_t views, std::size_t bases, std::size_t bytes);

  std::string path_, stem_;
  double tile_size_m_ = 0.0, radius_m_ = 0.0;
  std::int32_t window_edge_ = 0;  // tiles per axis of the largest window
  std::vector<Tile> tiles_;       // sorted by (north, east)
  std::vector<std::uint64_t> read_storage_;
  std::vector<LocateDb> read_dbs_;        // the tiles of one load, bound in read_storage_
  std::vector<const DbView*> view_slots_;  // open-addressing set of kept views (duplicate removal)
  std::vector<std::uint32_t> basis_map_;   // per read tile basis: merged basis or UINT32_MAX
  std::vector<std::size_t> basis_base_;    // first basis_map_ index of each read tile
  Side side_[2];
  int active_ = 0;
  std::size_t merged_capacity_ = 0, localizer_bytes_ = 0;
  double init_ms_ = 0.0;
  std::vector<std::string> init_files_;
  bool indexed_ = false;
};

}  // namespace mapfix::io
