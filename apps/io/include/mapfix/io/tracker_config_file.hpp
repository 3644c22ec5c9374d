#pragma once
// A tracker configuration file (mapfix-track --config FILE, the node's tracker.config): `key = value` lines
// setting TrackerConfig through the key table of core/track/tracker_config.hpp; `#` starts a comment. Every
// key, its unit and default: `mapfix-track --config-keys` (and docs/TRACKER.md).
#include <string>

#include "mapfix/io/auto_start.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix::io {

// Applies the file to *config. false with "FILE:LINE: ..." in *error for an unknown key, a bad or
// out-of-range value, a line that is not `key = value`, a key given twice, or inconsistent keys.
bool loadTrackerConfig(const std::string& path, TrackerConfig* config, std::string* error);
// mapfix-track's file: the same, and `locate.KEY = value` lines set the automatic start's localizer
// (io::autoStartKeys(), mapfix-track --config-keys lists them as locate.KEY).
bool loadTrackerConfig(const std::string& path, TrackerConfig* config, AutoStartOptions* locate,
                       std::string* error);
// Every key as a `key = default` line with its unit, range and meaning as a comment.
std::string describeTrackerConfig(const TrackerConfig& defaults);

}  // namespace mapfix::io
