#include <cmath>
#include <cstring>
#include <set>
#include <string>

#include "mapfix/track/tracker_config.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

TEST_CASE("every tracker config key is unique, in range by default, and round-trips its default") {
  const TrackerConfig defaults;
  std::set<std::string> names;
  for (const TrackerConfigKey& key : trackerConfigKeys()) {
    CAPTURE(key.name);
    CHECK(names.insert(key.name).second);
    CHECK(findTrackerConfigKey(key.name) == &key);
    const double v = trackerConfigValue(defaults, key);
    CHECK(v >= key.min);
    CHECK(v <= key.max);
    TrackerConfig c;
    REQUIRE(ok(setTrackerConfigValue(&c, key, v)));
    CHECK(trackerConfigValue(c, key) == doctest::Approx(v).epsilon(1e-12));
  }
  CHECK(names.size() > 60);
  CHECK(findTrackerConfigKey("no.such_key") == nullptr);
}

TEST_CASE("config values land in the config's own units, and bad values are refused") {
  TrackerConfig c;
  const TrackerConfigKey* angle = findTrackerConfigKey("match.max_angle_deg");
  REQUIRE(angle != nullptr);
  REQUIRE(ok(setTrackerConfigValue(&c, *angle, 10)));
  CHECK(c.match.max_angle_rad == doctest::Approx(10 * 3.14159265358979 / 180));
  const TrackerConfigKey* merge = findTrackerConfigKey("segments.merge_angle_deg");
  REQUIRE(ok(setTrackerConfigValue(&c, *merge, 30)));
  CHECK(c.features.segments.merge_angle_sin == doctest::Approx(0.5));
  const TrackerConfigKey* low = findTrackerConfigKey("canny.low_threshold");
  CHECK(setTrackerConfigValue(&c, *low, 12.5) == Status::kInvalidArgument);  // integer key
  CHECK(setTrackerConfigValue(&c, *low, 0) == Status::kInvalidArgument);     // below its range
  CHECK(setTrackerConfigValue(&c, *low, std::nan("")) == Status::kInvalidArgument);
  CHECK(c.features.canny.low_threshold == TrackerConfig().features.canny.low_threshold);
  const TrackerConfigKey* loss = findTrackerConfigKey("resection.loss");
  REQUIRE(ok(setTrackerConfigValue(&c, *loss, 1)));
  CHECK(c.resection.loss == RobustLoss::kHuber);
  const TrackerConfigKey* gate = findTrackerConfigKey("ekf.gate_probability");
  CHECK(setTrackerConfigValue(&c, *gate, 1.0) == Status::kInvalidArgument);  // a gate that never rejects
}

TEST_CASE("validateTrackerConfig names the first inconsistent key") {
  TrackerConfig c;
  const char* which = "x";
  CHECK(ok(validateTrackerConfig(c, &which)));
  CHECK(which == nullptr);
  c.features.canny.low_threshold = c.features.canny.high_threshold + 1;
  CHECK(validateTrackerConfig(c, &which) == Status::kInvalidArgument);
  REQUIRE(which != nullptr);
  CHECK(std::strcmp(which, "canny.high_threshold") == 0);
  c = TrackerConfig();
  c.pass_distance_px[2] = c.pass_distance_px[1] + 1;
  CHECK(validateTrackerConfig(c, &which) == Status::kInvalidArgument);
  CHECK(std::strcmp(which, "pass.third_px") == 0);
}

TEST_CASE("a pose needs min_lines, or the visible share's count up to its cap") {
  TrackerConfig c;
  CHECK(c.linesNeeded(40) == c.min_lines);  // the share is off by default
  c.min_line_share = 0.5;
  CHECK(c.linesNeeded(21) == 11);  // rounded up: 10.5 lines are not enough
  CHECK(c.linesNeeded(6) == c.min_lines);
  CHECK(c.linesNeeded(60) == 30);
  c.line_share_cap = 12;
  CHECK(c.linesNeeded(21) == 11);
  CHECK(c.linesNeeded(60) == 12);  // many small far pieces in view: the cap asks for 12
  c.min_lines = 14;
  CHECK(c.linesNeeded(60) == 14);  // min_lines is a floor the cap does not lower
  const TrackerConfigKey* share = findTrackerConfigKey("accept.min_line_share");
  REQUIRE(share != nullptr);
  CHECK(setTrackerConfigValue(&c, *share, 1.5) == Status::kInvalidArgument);
  REQUIRE(findTrackerConfigKey("accept.line_share_cap") != nullptr);
}
