#pragma once
// The tracker's settings by name, for configuration files (mapfix-track --config) and their
// documentation: one table of every tunable of TrackerConfig (its extractor, visible-line,
// matching, resection, hypothesis and EKF settings), each with its unit, range and meaning.
// Values are given in the key's unit (degrees where the name says `_deg`) and stored in the
// config's own unit. Pure: the file is read by the program, not here.
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix {

// The C++ type behind a key: double, int, std::size_t, std::uint32_t, bool, RobustLoss.
enum class ConfigValueKind : std::uint8_t { kReal, kInteger, kSize, kU32, kBool, kLoss };

struct TrackerConfigKey {
  const char* name;
  ConfigValueKind kind;
  double scale;  // stored value = file value * scale (degrees to radians)
  double min, max;  // allowed file values (inclusive)
  const char* help;
  void* (*field)(TrackerConfig&);
};

Span<const TrackerConfigKey> trackerConfigKeys();
// nullptr for an unknown name.
const TrackerConfigKey* findTrackerConfigKey(const char* name);
// kInvalidArgument for a value outside the key's range, a fraction given to an integer key, or a
// boolean other than 0 / 1.
[[nodiscard]] Status setTrackerConfigValue(TrackerConfig* config, const TrackerConfigKey& key, double value);
// The value in the key's unit (what a file would say).
double trackerConfigValue(const TrackerConfig& config, const TrackerConfigKey& key);
// Cross-key consistency (Canny thresholds ordered, matching distances shrinking, ...); kOk or
// kInvalidArgument with *which naming the first offending key.
[[nodiscard]] Status validateTrackerConfig(const TrackerConfig& config, const char** which);

}  // namespace mapfix
