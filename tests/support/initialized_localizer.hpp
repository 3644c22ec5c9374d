#pragma once
// A localizer initialized on its own arena, sized by Localizer::arenaBytes: the set-up most
// localization tests start with. Not copyable or movable: the localizer points into `memory`.
#include <vector>

#include "mapfix/base/arena.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

namespace mapfix::test {

struct InitializedLocalizer {
  std::vector<unsigned char> memory;
  Arena arena;
  Localizer localizer;

  InitializedLocalizer(const LocalizerConfig& config, const LocateDb& db)
      : memory(Localizer::arenaBytes(config, db)), arena(memory.data(), memory.size()) {
    REQUIRE(ok(localizer.init(config, db, &arena)));
  }
  InitializedLocalizer(const InitializedLocalizer&) = delete;
  InitializedLocalizer& operator=(const InitializedLocalizer&) = delete;
};

}  // namespace mapfix::test
