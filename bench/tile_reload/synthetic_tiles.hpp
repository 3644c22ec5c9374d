#pragma once
// Synthetic tile sets for the start-up scaling bench: many tiny but valid tiles (a coarse key
// table, 1-4 views of two lines each) on an irregular grid with holes, so io::TileReloader::init
// is measured on a city's tile count without building a city (docs/LOCALIZATION.md section 3).
#include <string>

namespace mapfix::bench {

// Writes about `count` tiles STEM_n<N>_e<E>.mfxdb of tile_size_m (a square grid with every
// seventh key left out: holes) and, when `index`, STEM.mfxtiles. false with *error.
bool writeSyntheticTiles(const std::string& stem, int count, double tile_size_m, bool index, std::string* error);

}  // namespace mapfix::bench
