#pragma once
// mapfix-track --init auto and mapfix-node: the absolute localizer (docs/LOCALIZATION.md) gives
// the tracker its first pose, and a new one whenever the tracker reports `lost`. One frame at a
// time, with that frame's AHRS roll and pitch as gravity (the localizer's vertical lines need it),
// so an AHRS is required.
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/tile_reloader.hpp"
#include "mapfix/model/scene.hpp"

namespace mapfix::io {

// The localizer's settings for a start. The defaults are the library's, except where the Castle
// eval's are stricter (bench/locate_eval/castle.cpp): 5 agreeing lines instead of 4 (4 let two
// wrong poses through there) and verification against the database views within 1 m of a
// hypothesis instead of its own view only. A wrong start is worse than a late one: the tracker
// then follows the wrong facade and the autopilot fuses it.
//
// On an exact map (`exact_map`; mapfix-track and mapfix-node set it when map.sigma_m is 0) the keys
// of exactMapChecks() that the configuration leaves unset take the values measured wrong-free on
// Castle-simu: the image's edges along each located pose's whole model outline (docs/TRACKER.md
// "Where the start happens": from frame 29 of 599 AHRS draws, 24 starts on a wrong pose without them,
// none with them), and the orbit rival (session 21: on a map a nanometre off, whose database views
// differ, the tower turned by 180 deg got through the others). On a map off by tenths of a metre
// they refuse right poses too, so not there.
// They need the model: without one given (setScene) or when it is not the database's, the start
// goes on without them and exactMapNote() says why.
struct AutoStartOptions {
  LocateFramesOptions locate = strictLocateOptions();
  bool exact_map = false;
  std::set<std::string> given;  // the keys setAutoStartOption() set: the exact-map values keep off them
  static LocateFramesOptions strictLocateOptions();
};
// The configuration's switch of the exact-map checks (0 or 1; setAutoStartOption takes it, and a
// program leaves AutoStartOptions::exact_map as given then).
constexpr const char* kExactMapKey = "exact_map_checks";
// The exact-map settings: each key (autoStartKeys()) with its value.
struct ExactMapCheck {
  const char* key;
  double value;
};
const std::vector<ExactMapCheck>& exactMapChecks();
// `options` with every exact-map key it was not given set (an outline climb left without the test
// it is a step of, by the keys given, is left off).
AutoStartOptions withExactMapChecks(const AutoStartOptions& options);

// The keys a configuration may set, named after LocalizerConfig's fields (mapfix-node:
// pose.locate.KEY; mapfix-track --config: locate.KEY).
// A flag is a bool field, set by 0 or 1.
enum class AutoStartKind { kNumber, kWhole, kFlag };
struct AutoStartKey {
  const char* name;
  double min, max;
  AutoStartKind kind;
  const char* help;
};
const std::vector<AutoStartKey>& autoStartKeys();
// Sets one key; false with *error "KEY VALUE: want RANGE" or "KEY: not a localizer key (KEYS)" (the
// caller prefixes its section: pose.locate., locate.).
bool setAutoStartOption(const std::string& key, double value, AutoStartOptions* options, std::string* error);
double autoStartOption(const AutoStartOptions& options, const AutoStartKey& key);
// Every key as `PREFIXkey = value  # help; range` lines (the defaults when options are the defaults),
// after a comment line on PREFIXexact_map_checks and the values it sets.
std::string describeAutoStartOptions(const AutoStartOptions& options, const std::string& prefix);

class AutoStart {
 public:
  // Loads the database (a file, or a tile set: the tiles around db.north_m, db.east_m merged, see
  // locate_tiles.hpp) and sizes the localizer for frames of intrinsics' width and height. A tile set
  // with an estimate goes through a TileReloader: the set's index is read here (an old set
  // without one: every tile, read and checked once), and the buffers and the localizer are sized
  // for the largest set moveTo() can load. mapfix-node runs this on its loader thread at the
  // first GPS fix (io::TileLoader::startWithInit).
  bool init(const LocateDbSource& db, const Intrinsics& intrinsics, const AutoStartOptions& options,
            std::string* error);
  bool init(const std::string& db_path, const Intrinsics& intrinsics, const AutoStartOptions& options,
            std::string* error) {
    LocateDbSource source;
    source.path = db_path;
    return init(source, intrinsics, options, error);
  }
  bool init(const std::string& db_path, const Intrinsics& intrinsics, std::string* error) {
    return init(db_path, intrinsics, AutoStartOptions(), error);
  }
  // The model for the options' edge check (edge_check_ratio > 0), set before init(): the tracker's,
  // which must be the database's (init() checks it against the database's lines and refuses
  // another). Its data must outlive the AutoStart. Without edge_check_ratio it is not used; with it
  // and no model, init() fails.
  void setScene(const SceneView& scene) {
    scene_ = scene;
    has_scene_ = true;
  }
  // true with *camera_T_model and its covariance (the tracker's order: rotation, translation) when it is
  // located; false when it is rejected (the reason is lastReason()) or on an error (*error set).
  // No allocation after init() (the node's tests assert it).
  bool locate(ConstImageU8 image, const RollPitchYaw& ahrs, Pose* camera_T_model, Matrix6d* covariance,
              std::string* error);
  const char* lastReason() const { return outcome_.result.reason; }
  // The last attempt ran out of its time budget (LocalizerConfig::time_budget_ms).
  bool lastOutOfTime() const { return outcome_.result.out_of_time; }
  // The options in use: init()'s, with the exact-map checks when they apply.
  const AutoStartOptions& options() const { return options_; }
  // Empty, or why the exact-map checks asked for (AutoStartOptions::exact_map) are off.
  const std::string& exactMapNote() const { return exact_map_note_; }
  // Which tiles init() (or the last move) loaded and which were missing (one file: loaded only).
  // After a move the report is rebuilt here (strings: it allocates; moveTo() does not).
  const LocateTileReport& tiles() const;
  // The tile buffers of a tile set loaded around an estimate (nullptr otherwise), for their sizes.
  const TileReloader* tileReloader() const { return reloader_.get(); }
  // A tile set loaded around a position estimate: moves the estimate (level frame, metres; the
  // radius of init()). Loads the tiles around the new estimate into the spare buffer and binds
  // the localizer to it only when they differ from the loaded ones; *reloaded says whether it
  // did. No heap allocation (the buffers were sized at init), but it reads and merges the tiles
  // on the calling thread: call it between frames, e.g. when the tracker is lost, at its last
  // tracked position. On an error (no tile there, a tile changed on disk) the loaded tiles stay
  // in use. No-op for one file or a source without an estimate.
  bool moveTo(double north_m, double east_m, bool* reloaded, std::string* error);
  // moveTo() in its two halves, for a loader thread (io::TileLoader): wantsMove() says whether the
  // estimate needs other tiles than the active ones; loadSpare() reads and merges them into the
  // spare buffer (any thread; the active set and the localizer are not touched, so frames go on
  // being located meanwhile; never two at once, nor during swapInSpare()); swapInSpare() binds the
  // localizer to them and makes them active (the frame thread, between frames; no allocation but
  // *error on a failure, the loaded tiles staying in use).
  bool wantsMove(double north_m, double east_m) const;
  bool loadSpare(double north_m, double east_m, std::string* error);
  bool swapInSpare(double north_m, double east_m, std::string* error);
  int attempts() const { return attempts_; }
  int located() const { return located_; }

 private:
  AutoStartOptions options_;
  LocateDbSource source_;
  Intrinsics intrinsics_;
  LoadedLocateDb db_;                      // one file, or a tile set loaded whole
  std::unique_ptr<TileReloader> reloader_;  // a tile set around an estimate
  mutable LocateTileReport tiles_;
  mutable bool tiles_stale_ = false;
  FrameLocator locator_;
  std::vector<ConstImageU8> frames_;
  std::vector<RollPitchYaw> ahrs_;
  LocateOutcome outcome_;
  int attempts_ = 0, located_ = 0;
  SceneView scene_;
  bool has_scene_ = false;
  std::string exact_map_note_;
  // The exact-map checks into options_ when asked for and the model fits `db` (before the locator).
  void useExactMapChecks(const LocateDb& db);
  // The model into the locator when the options ask for it (after its init).
  bool attachScene(const LocateDb& db, std::string* error);
};

}  // namespace mapfix::io
