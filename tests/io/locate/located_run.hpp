#pragma once
// One conventional localization on a fresh localizer and the heap allocations it made (none
// expected: core allocates nothing after init).
#include <cstddef>

#include "alloc_counter.hpp"
#include "initialized_localizer.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix_test.hpp"

namespace mapfix::test {

struct LocatedRun {
  LocateResult result;
  std::size_t allocations = 0;
};

inline LocatedRun locateOnce(const LocateDb& db, const LocateQuery& query, const LocalizerConfig& config) {
  InitializedLocalizer located(config, db);
  LocatedRun run;
  AllocationScope scope;
  REQUIRE(ok(located.localizer.locate(query, LocateMethod::kConventional, &run.result)));
  run.allocations = scope.count();
  return run;
}

}  // namespace mapfix::test
