#include "mapfix/io/auto_start.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mapfix/track/tracker.hpp"

namespace mapfix::io {

LocateFramesOptions AutoStartOptions::strictLocateOptions() {
  LocateFramesOptions o;
  o.localizer.min_inliers = 5;
  o.localizer.verify_radius_m = 1.0;
  return o;
}

namespace {

// Each key with its LocalizerConfig field (a real or a whole number).
struct Row {
  AutoStartKey key;
  double LocalizerConfig::*real;
  std::uint32_t LocalizerConfig::*whole;
};

const Row kRows[] = {
    {{"min_inliers", 3, 256, true, "agreeing lines a pose needs (a single frame)"},
     nullptr,
     &LocalizerConfig::min_inliers},
    {{"min_inlier_fraction", 0, 1, false, "share of the view's expected model lines found in the query"},
     &LocalizerConfig::min_inlier_fraction,
     nullptr},
    {{"verify_radius_m", -1, 1000, false,
      "verify against the database views this close to a hypothesis (0: its own view; -1: from the view "
      "spacing)"},
     &LocalizerConfig::verify_radius_m,
     nullptr},
    {{"time_budget_ms", 0, 60000, false,
      "the search stops and refuses the frame after this long (0: no budget)"},
     &LocalizerConfig::time_budget_ms,
     nullptr},
    {{"ambiguity_ratio", 0, 1, false, "refuse when a distinct pose scores this close to the best"},
     &LocalizerConfig::ambiguity_ratio,
     nullptr},
    {{"max_rms_px", 0.01, 100, false, "largest reprojection rms of an accepted pose"},
     &LocalizerConfig::max_rms_px,
     nullptr},
    {{"max_query_lines", 16, 4096, true, "image lines a query keeps (sizes buffers)"},
     nullptr,
     &LocalizerConfig::max_query_lines},
    {{"max_bases_per_query_line", 0, 1, true,
      "conventional query bases per image line (0: no cap, the default; 1: spread over the lines)"},
     nullptr,
     &LocalizerConfig::max_bases_per_query_line},
    {{"heading_window_rad", 0, 3.14159265358979, false,
      "the AHRS yaw is a compass good to this (radians): poses facing further from it are not tried "
      "(0: the yaw is not used, the default; a compass off by more gives confident wrong poses)"},
     &LocalizerConfig::heading_window_rad,
     nullptr},
    {{"covariance_map_sigma_m", 0, 100, false,
      "the map's error (metres) in the located pose's covariance, the tracker's start (0: the resection's "
      "own)"},
     &LocalizerConfig::covariance_map_sigma_m,
     nullptr},
};

std::size_t keyIndex(const std::string& name) {
  const std::vector<AutoStartKey>& keys = autoStartKeys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (name == keys[i].name) return i;
  }
  return keys.size();
}

std::string keyList() {
  std::string names;
  for (const AutoStartKey& k : autoStartKeys()) names += std::string(names.empty() ? "" : ", ") + k.name;
  return names;
}

std::string range(const AutoStartKey& k) {
  char buf[96];
  std::snprintf(buf, sizeof buf, k.whole ? "a whole number in [%.0f, %.0f]" : "a number in [%g, %g]", k.min,
                k.max);
  return buf;
}

}  // namespace

const std::vector<AutoStartKey>& autoStartKeys() {
  static const std::vector<AutoStartKey> keys = [] {
    std::vector<AutoStartKey> k;
    for (const Row& r : kRows) k.push_back(r.key);
    return k;
  }();
  return keys;
}

double autoStartOption(const AutoStartOptions& options, const AutoStartKey& key) {
  const std::size_t i = keyIndex(key.name);
  if (i == autoStartKeys().size()) return std::nan("");
  const Row& f = kRows[i];
  return f.real ? options.locate.localizer.*f.real : double(options.locate.localizer.*f.whole);
}

bool setAutoStartOption(const std::string& name, double value, AutoStartOptions* options,
                        std::string* error) {
  const std::size_t i = keyIndex(name);
  if (i == autoStartKeys().size()) return *error = name + ": not a localizer key (" + keyList() + ")", false;
  const AutoStartKey& k = autoStartKeys()[i];
  if (!(value >= k.min && value <= k.max) || (k.whole && value != std::floor(value))) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", value);
    return *error = std::string(k.name) + " " + got + ": want " + range(k), false;
  }
  if (kRows[i].real)
    options->locate.localizer.*kRows[i].real = value;
  else
    options->locate.localizer.*kRows[i].whole = std::uint32_t(value);
  return true;
}

std::string describeAutoStartOptions(const AutoStartOptions& options, const std::string& prefix) {
  std::string out;
  for (const AutoStartKey& k : autoStartKeys()) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", autoStartOption(options, k));
    out += prefix + k.name + " = " + value + "  # " + k.help + "; " + range(k) + "\n";
  }
  return out;
}

bool AutoStart::init(const LocateDbSource& db, const Intrinsics& intrinsics, const AutoStartOptions& options,
                     std::string* error) {
  options_ = options;
  source_ = db;
  intrinsics_ = intrinsics;
  frames_.reserve(1);
  ahrs_.reserve(1);
  outcome_.frame_poses.reserve(1);  // one pose per single-frame query: locate() must not grow it
  std::error_code ec;
  if (!db.near_set || std::filesystem::is_regular_file(db.path, ec)) {
    reloader_.reset();
    if (!loadLocateDbSource(db, &db_, &tiles_, error)) return false;
    return locator_.init(db_.db, intrinsics, options.locate, error);
  }
  reloader_ = std::make_unique<TileReloader>();
  if (!reloader_->init(db.path, db.radius_m, FrameLocator::localizerConfig(options.locate), error) ||
      !reloader_->load(db.north_m, db.east_m, error))
    return false;
  reloader_->swap();
  tiles_stale_ = true;
  return locator_.init(reloader_->active(), intrinsics, options.locate, error, reloader_->localizerBytes());
}

const LocateTileReport& AutoStart::tiles() const {
  if (tiles_stale_ && reloader_) tiles_ = reloader_->report();
  tiles_stale_ = false;
  return tiles_;
}

bool AutoStart::wantsMove(double north_m, double east_m) const {
  return reloader_ && !(reloader_->windowAround(north_m, east_m) == reloader_->activeWindow());
}

bool AutoStart::loadSpare(double north_m, double east_m, std::string* error) {
  return reloader_ && reloader_->load(north_m, east_m, error);
}

bool AutoStart::swapInSpare(double north_m, double east_m, std::string* error) {
  // The localizer stays on the active set until the new one is bound.
  if (!reloader_ || !locator_.rebind(reloader_->spare(), error)) return false;
  reloader_->swap();
  source_.north_m = north_m;
  source_.east_m = east_m;
  tiles_stale_ = true;
  return true;
}

bool AutoStart::moveTo(double north_m, double east_m, bool* reloaded, std::string* error) {
  *reloaded = false;
  if (!wantsMove(north_m, east_m)) return true;
  if (!loadSpare(north_m, east_m, error) || !swapInSpare(north_m, east_m, error)) return false;
  *reloaded = true;
  return true;
}

bool AutoStart::locate(ConstImageU8 image, const RollPitchYaw& ahrs, Pose* camera_T_model,
                       Matrix6d* covariance, std::string* error) {
  frames_.assign(1, image);
  ahrs_.assign(1, ahrs);
  ++attempts_;
  // Single frames are perspective queries: the conventional table (the enhanced one is for sweeps).
  if (!locator_.locate(frames_, ahrs_, LocateMethod::kConventional, &outcome_, error)) return false;
  if (!ok(outcome_.result.status) || outcome_.frame_poses.empty()) return false;
  ++located_;
  *camera_T_model = outcome_.frame_poses.front();
  // The localizer reports the resection's (dt, dw); the tracker's filter takes (rotation, translation).
  *covariance = resectionToEkfCovariance(*camera_T_model, outcome_.result.covariance);
  return true;
}

}  // namespace mapfix::io
