#include "mapfix/io/auto_start.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mapfix/io/locate_scene.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix::io {

LocateFramesOptions AutoStartOptions::strictLocateOptions() {
  LocateFramesOptions o;
  o.localizer.min_inliers = 5;
  o.localizer.verify_radius_m = 1.0;
  return o;
}

namespace {

// Each key with its LocalizerConfig field (a real, a whole number or a flag: one of the three set).
struct Row {
  AutoStartKey key;
  double LocalizerConfig::*real;
  std::uint32_t LocalizerConfig::*whole;
  bool LocalizerConfig::*flag;
};

constexpr AutoStartKind kNumber = AutoStartKind::kNumber, kWhole = AutoStartKind::kWhole,
                        kFlag = AutoStartKind::kFlag;

Row realKey(const char* name, double min, double max, const char* help, double LocalizerConfig::*field) {
  return {{name, min, max, kNumber, help}, field, nullptr, nullptr};
}
Row wholeKey(const char* name, double min, double max, const char* help,
             std::uint32_t LocalizerConfig::*field) {
  return {{name, min, max, kWhole, help}, nullptr, field, nullptr};
}
Row flagKey(const char* name, const char* help, bool LocalizerConfig::*field) {
  return {{name, 0, 1, kFlag, help}, nullptr, nullptr, field};
}

const Row kRows[] = {
    wholeKey("min_inliers", 3, 256, "agreeing lines a pose needs (a single frame)",
             &LocalizerConfig::min_inliers),
    realKey("min_inlier_fraction", 0, 1, "share of the view's expected model lines found in the query",
            &LocalizerConfig::min_inlier_fraction),
    realKey(
        "verify_radius_m", -1, 1000,
        "verify against the database views this close to a hypothesis (0: its own view; -1: from the view "
        "spacing)",
        &LocalizerConfig::verify_radius_m),
    realKey("time_budget_ms", 0, 60000,
            "the search stops and refuses the frame after this long (0: no budget)",
            &LocalizerConfig::time_budget_ms),
    realKey("ambiguity_ratio", 0, 1, "refuse when a distinct pose scores this close to the best",
            &LocalizerConfig::ambiguity_ratio),
    realKey("max_rms_px", 0.01, 100, "largest reprojection rms of an accepted pose",
            &LocalizerConfig::max_rms_px),
    wholeKey("max_query_lines", 16, 4096, "image lines a query keeps (sizes buffers)",
             &LocalizerConfig::max_query_lines),
    wholeKey("max_bases_per_query_line", 0, 1,
             "conventional query bases per image line (0: no cap, the default; 1: spread over the lines)",
             &LocalizerConfig::max_bases_per_query_line),
    flagKey("cap_adds_best_bases",
            "with max_bases_per_query_line 1, also vote the best bases the cap left out, so that the "
            "ambiguity rule still sees every rival of the uncapped vote (0: not, the default)",
            &LocalizerConfig::cap_adds_best_bases),
    realKey("heading_window_rad", 0, 3.14159265358979,
            "the AHRS yaw is a compass good to this (radians): poses facing further from it are not tried "
            "(0: the yaw is not used, the default; a compass off by more gives confident wrong poses)",
            &LocalizerConfig::heading_window_rad),
    realKey("rival_rms_ratio", 0, 100,
            "the runner-up within the ambiguity ratio is resected too, and is no rival when it stays at "
            "its pose and fits its control points worse than this x the best's rms (0: off, the default)",
            &LocalizerConfig::rival_rms_ratio),
    wholeKey("rival_min_control_points", 4, 4096,
             "control points both resections need before rival_rms_ratio compares their rms",
             &LocalizerConfig::rival_min_control_points),
    realKey("max_position_std_m", 0, 1000,
            "refuse a pose whose position its control points fix less well than this standard deviation "
            "(metres; 0: no test)",
            &LocalizerConfig::max_position_std_m),
    realKey("position_map_sigma_m", 0, 100,
            "the map's error (metres) the position test adds to each control point (0: the pixels only, "
            "the default, which max_position_std_m was measured with)",
            &LocalizerConfig::position_map_sigma_m),
    realKey(
        "covariance_map_sigma_m", 0, 100,
        "the map's error (metres) in the located pose's covariance, the tracker's start (0: the resection's "
        "own)",
        &LocalizerConfig::covariance_map_sigma_m),
    realKey("covariance_min_rms_px", 0, 100,
            "the located pose's covariance scaled by its resection's RMS held to at least this (pixels; 0: "
            "off, the default): a chance close fit of few corners is not told to the tracker as exact",
            &LocalizerConfig::covariance_min_rms_px),
    realKey(
        "edge_check_ratio", 0, 100,
        "a single frame refused as ambiguous is located when the image's edges show this x more of the "
        "best pose's model outline than of its rival's (0: off, the default; 1.5 measured on Castle-simu; "
        "needs the tracker's model, the database's; costs two depth renders and resections on ambiguous "
        "frames only)",
        &LocalizerConfig::edge_check_ratio),
    realKey(
        "edge_check_min_share", 0, 1,
        "with edge_check_ratio, the share of the best pose's model outline the image must show before the "
        "check speaks",
        &LocalizerConfig::edge_check_min_share),
    realKey("min_matched_visible_share", 0, 1,
            "a single frame is refused when its pose sees less than this share of its own matched model "
            "lines' length (0: off, the default; 0.5 refused the block's two far wrong frames and kept every "
            "right pose measured; needs the tracker's model, the database's; one depth render per located "
            "frame)",
            &LocalizerConfig::min_matched_visible_share),
    realKey(
        "min_pose_edge_share", 0, 1,
        "a single frame is refused when the image's edges show less than this share of its resected "
        "pose's visible model outline, horizontals too (0: off, the default; 0.5 measured on Castle-simu, "
        "where near-wrong poses show 0.20-0.40 and right ones 0.68-0.93 but one; on the outdoor block "
        "right poses show 0.30-0.77; needs the tracker's model, the database's; one depth render per "
        "located frame)",
        &LocalizerConfig::min_pose_edge_share),
    realKey("outline_rival_ratio", 0, 100,
            "a single frame is refused as ambiguous when its runner-up, at its hypothesis or resected, "
            "shows at least this x the image-edge hits of the best's resected outline (0: off, the "
            "default; 1 measured on Castle-simu, where right frames' runner-ups show at most 0.74 x; needs "
            "the tracker's model; two resections and up to three depth renders per frame with a runner-up)",
            &LocalizerConfig::outline_rival_ratio),
    realKey("outline_climb_step_rad", 0, 0.1,
            "with outline_rival_ratio: the runner-up's pose, and the best's when the runner-up then reaches "
            "the ratio, first turned and moved to their most image-edge hits, from this step halved once "
            "(0: off, the default; 0.0087 = 0.5 deg measured on Castle-simu: 8 -> 5 wrong of 10000 unseen "
            "frames, no right one lost; up to about 50 more depth renders per frame with a runner-up)",
            &LocalizerConfig::outline_climb_step_rad),
    realKey("located_climb_max_turn_rad", 0, 0.2,
            "with outline_climb_step_rad: a single frame is refused when climbing its located pose onto the "
            "image's edges turns it by more than this (0: off, the default; 0.0175 = 1 deg measured on "
            "Castle-simu: a pose resected 2.1 deg off climbs 2.8 deg, right ones at most 0.5 deg; needs the "
            "tracker's model; one climb per located frame)",
            &LocalizerConfig::located_climb_max_turn_rad),
    realKey(
        "orbit_rival_ratio", 0, 100,
        "a single frame is refused as ambiguous when its located pose carried 90, 180 or 270 deg round "
        "the vertical through its matched lines (their mean, and the centre of the turn that lands them on "
        "model lines), climbed onto the image's edges (outline_climb_step_rad), shows at least this times "
        "the located pose's climbed hits (0: off, the library default; 0.8 measured on Castle-simu: the "
        "tower turned by 90 or 180 deg refused, no right frame lost on maps within 0.5 mm; needs the "
        "tracker's model; three to six renders and climbs per located frame)",
        &LocalizerConfig::orbit_rival_ratio),
    flagKey(
        "vote_table_dilated",
        "vote from a table dilated at start-up: the same decisions, the vote about 7x faster, the table's "
        "memory about 9x (0: not, the default)",
        &LocalizerConfig::vote_table_dilated),
    flagKey("refit_tilt_before_ranking",
            "a single frame is also refused as ambiguous when its best and runner-up, their AHRS roll / "
            "pitch re-fitted (1 deg prior, 3 deg at most), rank the other way or come within "
            "ambiguity_ratio (0: not, the default; a refusal test only: on 49 unseen Castle-simu AHRS draws "
            "17 -> 7 wrong, 784 -> 771 right frames of 1960; needs no model)",
            &LocalizerConfig::refit_tilt_before_ranking),
    realKey("single_leave_line_out_max_turn_rad", 0, 3.14159265358979,
            "a single frame's resection is run again without each matched line in turn, and the frame "
            "is refused when that turns the pose by more than this (radians) or leaves fewer than 4 control "
            "points (0: off, the default; pi: only a pose resting on one line's corners is refused; needs "
            "no model)",
            &LocalizerConfig::single_leave_line_out_max_turn_rad),
    realKey("covariance_map_point_sigma_m", 0, 100,
            "each control point's own map error (metres) in the reported covariance of sweeps solved over "
            "all frames only (a single frame's start does not read it; 0: none)",
            &LocalizerConfig::covariance_map_point_sigma_m),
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
  return names + ", " + kExactMapKey;  // the switch is a key too, though no LocalizerConfig field
}

std::string range(const AutoStartKey& k) {
  if (k.kind == kFlag) return "0 or 1";
  char buf[96];
  std::snprintf(buf, sizeof buf, k.kind == kWhole ? "a whole number in [%.0f, %.0f]" : "a number in [%g, %g]",
                k.min, k.max);
  return buf;
}

void setField(const Row& f, double value, LocalizerConfig* c) {
  if (f.real)
    c->*f.real = value;
  else if (f.whole)
    c->*f.whole = std::uint32_t(value);
  else
    c->*f.flag = value != 0;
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
  const LocalizerConfig& c = options.locate.localizer;
  if (f.real) return c.*f.real;
  return f.whole ? double(c.*f.whole) : (c.*f.flag ? 1.0 : 0.0);
}

bool setAutoStartOption(const std::string& name, double value, AutoStartOptions* options,
                        std::string* error) {
  if (name == kExactMapKey) {  // not a LocalizerConfig field: the switch of the exact-map checks
    if (value != 0 && value != 1) return *error = name + ": want 0 or 1", false;
    options->exact_map = value != 0;
    options->given.insert(name);
    return true;
  }
  const std::size_t i = keyIndex(name);
  if (i == autoStartKeys().size()) return *error = name + ": not a localizer key (" + keyList() + ")", false;
  const AutoStartKey& k = autoStartKeys()[i];
  if (!(value >= k.min && value <= k.max) || (k.kind != kNumber && value != std::floor(value))) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", value);
    return *error = std::string(k.name) + " " + got + ": want " + range(k), false;
  }
  setField(kRows[i], value, &options->locate.localizer);
  options->given.insert(k.name);
  return true;
}

const std::vector<ExactMapCheck>& exactMapChecks() {
  // docs/examples/exact_map_auto_start.cfg's locate lines: 4 agreeing lines, as the outline tests
  // refuse what the fifth did; the outline floor and rival; their climb; the located climb; the
  // orbit rival (session 21: a map a nanometre off puts other database views under the same model,
  // and on them the tower turned by 90 or 180 deg got through the others).
  static const std::vector<ExactMapCheck> checks = {
      {"min_inliers", 4},
      {"edge_check_ratio", 1.5},
      {"min_pose_edge_share", 0.5},
      {"outline_rival_ratio", 1.0},
      {"outline_climb_step_rad", 0.0087},
      {"located_climb_max_turn_rad", 0.0175},
      {"orbit_rival_ratio", 0.8},
  };
  return checks;
}

AutoStartOptions withExactMapChecks(const AutoStartOptions& options) {
  AutoStartOptions out = options;
  LocalizerConfig& c = out.locate.localizer;
  for (const ExactMapCheck& check : exactMapChecks()) {
    if (out.given.count(check.key) == 0) setField(kRows[keyIndex(check.key)], check.value, &c);
  }
  // A given climb step of 0 leaves both climb tests unpaired; a given step with every test it is a
  // step of turned off leaves the step. Each not given goes off; a given one is init's error.
  for (UnpairedKey unpaired = unpairedKey(c); unpaired.key != nullptr && out.given.count(unpaired.key) == 0;
       unpaired = unpairedKey(c))
    setField(kRows[keyIndex(unpaired.key)], 0.0, &c);
  return out;
}

std::string describeAutoStartOptions(const AutoStartOptions& options, const std::string& prefix) {
  std::string out = "# " + prefix + kExactMapKey +
                    " = 0 or 1: the exact-map checks (mapfix-track, mapfix-node: 1 when map.sigma_m is 0); "
                    "each key they set:";
  for (const ExactMapCheck& check : exactMapChecks()) {
    char value[32];
    std::snprintf(value, sizeof value, " %g", check.value);
    out += std::string(" ") + check.key + value;
  }
  out += "\n";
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
  exact_map_note_.clear();
  // Before the localizer, which refuses an unpaired setting too but cannot say which.
  const UnpairedKey unpaired = unpairedKey(options.locate.localizer);
  if (unpaired.key != nullptr)
    return *error = std::string(unpaired.key) + " needs " + unpaired.needs +
                    " (the climb is a step of those tests)",
           false;
  source_ = db;
  intrinsics_ = intrinsics;
  frames_.reserve(1);
  ahrs_.reserve(1);
  outcome_.frame_poses.reserve(1);  // one pose per single-frame query: locate() must not grow it
  std::error_code ec;
  if (!db.near_set || std::filesystem::is_regular_file(db.path, ec)) {
    reloader_.reset();
    if (!loadLocateDbSource(db, &db_, &tiles_, error)) return false;
    useExactMapChecks(db_.db);
    return locator_.init(db_.db, intrinsics, options_.locate, error) && attachScene(db_.db, error);
  }
  reloader_ = std::make_unique<TileReloader>();
  if (!reloader_->init(db.path, db.radius_m, FrameLocator::localizerConfig(options.locate), error) ||
      !reloader_->load(db.north_m, db.east_m, error))
    return false;
  reloader_->swap();
  tiles_stale_ = true;
  // The outline checks take no localizer memory: the reloader's sizing above still holds.
  useExactMapChecks(reloader_->active());
  return locator_.init(reloader_->active(), intrinsics, options_.locate, error,
                       reloader_->localizerBytes()) &&
         attachScene(reloader_->active(), error);
}

void AutoStart::useExactMapChecks(const LocateDb& db) {
  if (!options_.exact_map) return;
  std::string why;
  if (!has_scene_) {
    exact_map_note_ = "the exact-map checks are off: no model given to the localizer";
  } else if (!checkSceneFitsDb(db, scene_, &why)) {
    exact_map_note_ = "the exact-map checks are off: " + why;
  } else {
    options_ = withExactMapChecks(options_);
  }
}

bool AutoStart::attachScene(const LocateDb& db, std::string* error) {
  if (!needsScene(options_.locate.localizer)) return true;
  // Named after the key that asked for the model.
  const std::string key = sceneKey(options_.locate.localizer);
  if (!has_scene_) return *error = key + " needs the model (the tracker's, the database's)", false;
  if (!checkSceneFitsDb(db, scene_, error)) return *error = key + ": " + *error, false;
  return locator_.useScene(scene_, error);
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
