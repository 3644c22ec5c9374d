// mapfix-locate: absolute localization of frames (or yaw sweeps) against a database built by
// mapfix-db, with no prior pose (docs/LOCALIZATION.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "locate_overlay.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/locate_scene.hpp"
#include "mapfix/io/locate_tiles.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"

namespace {

using namespace mapfix;

const char* kUsage =
    "usage: mapfix-locate --db DB [--near N,E[,R]] [--radius M] --intrinsics fx,fy,cx,cy[,...]\n"
    "                     --frames PATTERN [--first N] [--last N]\n"
    "                     --ahrs FILE [--sweep K] [--method conventional|enhanced] [--verify-radius M]\n"
    "                     [--min-lines N] [--time-budget MS] [--lines corners|segments|both] "
    "[--classify 0|1]\n"
    "                     [--similarity ncc|coverage] [--sweep-resection one|all] [--map-accuracy M]\n"
    "                     [--sweep-vp 0|1] [--unfixed-frames refuse|unposed] [--map-sigma M]\n"
    "                     [--bases-per-line 0|1] [--heading-window DEG]\n"
    "                     [--model FILE [--place 4x4FILE] [--model FILE ...] [--up AXIS]]\n"
    "                     [--edge-check RATIO [--edge-check-min-share S]] [--min-visible S]\n"
    "                     [--min-outline S] [--outline-rival R] [--outline-climb DEG]\n"
    "                     [--max-climb-turn DEG] [--orbit-rival R]\n"
    "                     [--dilated-votes] [--refit-tilt] [--leave-line-out DEG]\n"
    "                     [--overlay DIR] --out FILE.csv\n"
    "  --db DB: a database file, or a tile set (mapfix-db --tile-size): a prefix of DB_n<N>_e<E>.mfxdb\n"
    "  files or their directory. --near N,E (level-frame metres) loads only the tiles within --radius M\n"
    "  (default half a tile) of that position estimate, merged into one database; without it every tile.\n"
    "  --verify-radius M: also verify against the database views this close to a hypothesis; default:\n"
    "  twice the database's median view spacing for single frames, 0 for sweeps.\n"
    "  --lines: query lines from corner-paired features (default), gravity-aligned segments, or both\n"
    "  (segments where no feature lies); --classify 0 puts segment lines in both classes.\n"
    "  --similarity: how the enhanced method compares series: the seed's NCC, or the one-sided coverage\n"
    "  of the database series by the query's (extra query lines, clutter, cost nothing).\n"
    "  --time-budget MS: a frame (or sweep) whose hashing and verification take longer is rejected\n"
    "  ('time budget spent'); 0 (default) = no budget.\n"
    "  --map-accuracy M: the model's error in metres; a model line is consistent within M / its depth\n"
    "  (view units) when that is wider than the fixed tolerance. 0 (default): the fixed tolerance.\n"
    "  --ahrs gives roll and pitch (gravity) of every frame; with --sweep K, groups of K frames are one\n"
    "  360-degree sweep (yaw differences used) and every frame of a located sweep gets its pose.\n"
    "  --sweep-resection: a sweep's final pose from the P2P of its best frame (one, default) or from the\n"
    "  corners of all its frames with each frame's attitude fitted (all; refused when a frame has none).\n"
    "  --sweep-vp 1: with --sweep-resection all, the frames' horizontal segments also fix their pitch\n"
    "  (vanishing points of the database's wall directions; mapfix-db stores them since session 8).\n"
    "  --unfixed-frames unposed: with --sweep-resection all, a frame whose attitude is not fixed is\n"
    "  written 'rejected' instead of refusing its whole sweep (use with --sweep-vp 1: without it a\n"
    "  room's fixed frames were 7 cm off, docs/LOCALIZATION.md section 7).\n"
    "  --map-sigma M: the model's error in metres in the reported covariance (the CSV's std columns):\n"
    "  the seen block moved rigidly by M per axis and turned by M over twice the control points'\n"
    "  spread, which the resection's residuals cannot show. 0 (default): the resection's own.\n"
    "  --bases-per-line 0|1: the conventional method's query bases: the best-scored 48 whatever their\n"
    "  lines (0, default) or each image line in at most one (1: 5x cheaper, more places in the evals,\n"
    "  but the poses it adds are ones whose rival it never tried; docs/LOCALIZATION.md section 7).\n"
    "  --heading-window DEG: the AHRS yaw is a compass good to DEG degrees: poses facing further from\n"
    "  it are not tried (a building turned by 90 or 180 degrees is then no rival). 0 (default): the yaw\n"
    "  is not used. A compass off by more than DEG gives confident wrong poses: the window must hold\n"
    "  its whole error (docs/LOCALIZATION.md section 7, Castle-simu, session 10).\n"
    "  --model FILE [--place 4x4FILE] ... [--up AXIS]: the model the database was built from, as given to\n"
    "  mapfix-db (same files, order, placements; --up defaults to the database's, another is refused);\n"
    "  checked against the database's lines (a model in another frame is refused, exit 1).\n"
    "  --edge-check RATIO (needs --model; 0 = off, the default): a single frame refused as ambiguous is\n"
    "  located when the image's edges show RATIO x more of the best pose's model outline than of its\n"
    "  rival's, and at least --edge-check-min-share S (0.5) of the best's. 1.5 was measured on\n"
    "  Castle-simu (16 -> 29 of 40 located, 0 wrong); it costs two depth renders and resections on\n"
    "  ambiguous frames only (docs/LOCALIZATION.md section 7, session 11 edge check). The number is the\n"
    "  ratio (mapfix-locate-eval's --edge-check 1 means 1.5); one below 1.5 is run with a warning.\n"
    "  --min-visible S (needs --model; 0 = off, the default): a single frame is refused when its\n"
    "  resected pose sees less than S of its own matched model lines' length (the hidden-line test at\n"
    "  the pose). 0.5 refuses the two far wrong block frames of session 11's audit (0.09 and 0.00) and\n"
    "  kept every right pose measured (0.66-1.00; docs/LOCALIZATION.md section 7, session 12).\n"
    "  --min-outline S (needs --model; 0 = off, the default): a single frame is refused when the\n"
    "  image's edges show less than S of its resected pose's visible model outline (every edge, the\n"
    "  horizontals too). 0.5 was measured on Castle-simu: near-wrong poses a few degrees off show\n"
    "  0.20-0.40, right ones 0.68-0.93 but one; on the outdoor block right poses show 0.30-0.77.\n"
    "  --outline-rival R (needs --model; 0 = off): a single frame is refused as ambiguous when its\n"
    "  runner-up, at its hypothesis or resected, shows at least R x the image-edge hits of the best's\n"
    "  outline (1 measured on Castle-simu: the tower turned by 90 degrees; docs/LOCALIZATION.md\n"
    "  section 7, Castle-simu, session 14).\n"
    "  --outline-climb DEG (with --outline-rival or --max-climb-turn; 0 = off): before that comparison\n"
    "  the runner-up's pose, and the best's when the runner-up then reaches R, is turned and moved to\n"
    "  its most image-edge hits (steps of DEG, then DEG / 2). 0.5 measured on Castle-simu: 8 -> 5 wrong\n"
    "  of 10000 unseen frames, no right one lost (session 15).\n"
    "  --max-climb-turn DEG (with --outline-climb; 0 = off): a single frame is refused when climbing its\n"
    "  located pose onto the image's edges turns it by more than DEG: the image puts the model's outline\n"
    "  elsewhere than the pose's corners did. 1 measured on Castle-simu: a pose resected 2.1 deg off\n"
    "  climbs 2.8 deg, right ones at most 0.5 deg (session 17).\n"
    "  --orbit-rival R (needs --model; 0 = off): a single frame is refused as ambiguous when its located\n"
    "  pose carried 90, 180 or 270 degrees round the vertical through its matched lines (their mean, and\n"
    "  the centre of the turn that lands them on model lines), climbed onto the image's edges\n"
    "  (--outline-climb), shows at least R x the located pose's hits. 0.8 measured on Castle-simu: the\n"
    "  tower turned by 90 or 180 degrees refused, no right frame lost on maps within 0.5 mm (sessions\n"
    "  20, 21).\n"
    "  --dilated-votes: vote from a table dilated at start-up: the same decisions, the vote about 7x\n"
    "  faster, the table's memory about 9x (docs/LOCALIZATION.md section 7, outdoor block, session 11).\n"
    "  --refit-tilt: a single frame is also refused as ambiguous when its best and runner-up hypotheses,\n"
    "  each with its roll / pitch re-fitted about the AHRS's (1 deg prior, at most 3 deg), rank the\n"
    "  other way or come within the ambiguity ratio: an AHRS tilt error that cost the true pose its\n"
    "  lines no longer hands the frame to a turned twin. A refusal test only (the poses are the\n"
    "  AHRS-tilt ones); on 49 unseen Castle-simu AHRS draws 17 -> 7 wrong, 784 -> 771 right of 1960\n"
    "  (docs/LOCALIZATION.md section 7, Castle-simu, session 12 tilt re-fit).\n"
    "  --leave-line-out DEG (0 = off, the default; needs no model): a single frame's resection is run\n"
    "  again without each matched line in turn; the frame is refused when that turns the pose by more\n"
    "  than DEG degrees, or leaves fewer than 4 control points ('the pose rests on one line's\n"
    "  corners'). 180 refuses only the latter. A near-wrong pose pulled by one line matched to the\n"
    "  wrong model edge is no fix (docs/LOCALIZATION.md section 7, Castle-simu, session 13).\n"
    "  --overlay DIR: DIR/overlay_NNNN.png per frame: the query's vertical lines (Left blue, Right\n"
    "  magenta), the model's lines at the pose (found green, expected but not found red), a rejected\n"
    "  frame's best hypothesis in yellow, its runner-up in cyan; border green (located), yellow or\n"
    "  red (rejected).\n";

struct Options {
  std::string frames, ahrs, out, overlay_dir;
  io::LocateDbSource db;
  std::vector<io::ModelFile> models;  // --model: the database's model (the edge check's outline)
  bool up_set = false;
  UpAxis up = UpAxis::kPosZ;
  Intrinsics intrinsics;
  int first = 1, last = -1, sweep = 1;
  io::LocateFramesOptions locate;
  bool intrinsics_set = false, method_set = false;
  LocateMethod method = LocateMethod::kConventional;
};

// LocalizerConfig::edge_check_ratio as measured (docs/LOCALIZATION.md section 7, session 11 edge check).
constexpr double kMeasuredEdgeCheckRatio = 1.5;

// A flag with two words: *second is whether v is the second one.
bool pickOne(const std::string& key, const std::string& v, const char* first, const char* second,
             bool* is_second, std::string* error) {
  if (v != first && v != second) {
    *error = key + " wants " + first + " or " + second;
    return false;
  }
  *is_second = v == second;
  return true;
}

// A number in [lo, hi] for `key`, the whole text read.
bool parseNumber(const std::string& key, const std::string& v, double lo, double hi, double* out,
                 std::string* error) {
  char* end = nullptr;
  *out = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(*out >= lo && *out <= hi)) {
    char range[64];
    std::snprintf(range, sizeof range, " wants a number in [%g, %g]", lo, hi);
    *error = key + range + ", not '" + v + "'";
    return false;
  }
  return true;
}

// The database's model and the edge check that walks its outline: --model, --place, --up,
// --edge-check, --edge-check-min-share, --min-visible, --min-outline, --outline-rival,
// --outline-climb, --max-climb-turn, --orbit-rival. *taken: k is
// one of them.
bool parseModelOption(const std::string& k, const std::string& v, Options* o, bool* taken,
                      std::string* error) {
  *taken = true;
  LocalizerConfig& c = o->locate.localizer;
  if (k == "--model") {
    o->models.push_back(io::ModelFile{v, Eigen::Matrix4d::Identity()});
  } else if (k == "--place") {
    Pose placement;
    if (o->models.empty()) return *error = "--place must follow the --model it places", false;
    if (!io::loadInitPose(v, &placement, error)) return false;
    o->models.back().model_T_file = placement.matrix();
  } else if (k == "--up") {
    const Result<UpAxis> up = parseUpAxis(v.c_str());
    if (!up) return *error = "--up wants one of +x -x +y -y +z -z", false;
    o->up = *up;
    o->up_set = true;
  } else if (k == "--edge-check") {
    return parseNumber(k, v, 0, 100, &c.edge_check_ratio, error);
  } else if (k == "--edge-check-min-share") {
    return parseNumber(k, v, 0, 1, &c.edge_check_min_share, error);
  } else if (k == "--min-visible") {
    return parseNumber(k, v, 0, 1, &c.min_matched_visible_share, error);
  } else if (k == "--min-outline") {
    return parseNumber(k, v, 0, 1, &c.min_pose_edge_share, error);
  } else if (k == "--outline-rival") {
    return parseNumber(k, v, 0, 100, &c.outline_rival_ratio, error);
  } else if (k == "--outline-climb") {
    double deg = 0;
    if (!parseNumber(k, v, 0, 5, &deg, error)) return false;
    c.outline_climb_step_rad = deg * 3.14159265358979 / 180.0;
  } else if (k == "--max-climb-turn") {
    double deg = 0;
    if (!parseNumber(k, v, 0, 10, &deg, error)) return false;
    c.located_climb_max_turn_rad = deg * 3.14159265358979 / 180.0;
  } else if (k == "--orbit-rival") {
    return parseNumber(k, v, 0, 100, &c.orbit_rival_ratio, error);
  } else {
    *taken = false;
  }
  return true;
}

// The flag, with its value's name, that sets each LocalizerConfig key the checks after parsing
// name (io::sceneKey, io::unpairedKey): the one place the errors learn the flags from.
struct KeyFlag {
  const char* key;
  const char* flag;
  const char* value;
};
constexpr KeyFlag kKeyFlags[] = {
    {"edge_check_ratio", "--edge-check", "R"},
    {"min_matched_visible_share", "--min-visible", "S"},
    {"min_pose_edge_share", "--min-outline", "S"},
    {"outline_rival_ratio", "--outline-rival", "R"},
    {"outline_climb_step_rad", "--outline-climb", "DEG"},
    {"located_climb_max_turn_rad", "--max-climb-turn", "DEG"},
    {"orbit_rival_ratio", "--orbit-rival", "R"},
};

const KeyFlag* flagOf(const std::string& key) {
  for (const KeyFlag& f : kKeyFlags)
    if (key == f.key) return &f;
  return nullptr;
}

std::string flagName(const std::string& key) {
  const KeyFlag* f = flagOf(key);
  return f != nullptr ? f->flag : key;  // a key without a flag (a report) is named as it is
}

// "a or b" -> "--a A or --b B".
std::string flagsWithValues(const std::string& keys) {
  std::string out;
  for (std::size_t from = 0;;) {
    const std::size_t at = keys.find(" or ", from);
    const std::string key = keys.substr(from, at == std::string::npos ? std::string::npos : at - from);
    const KeyFlag* f = flagOf(key);
    out += f != nullptr ? std::string(f->flag) + " " + f->value : key;
    if (at == std::string::npos) return out;
    out += " or ";
    from = at + 4;
  }
}

bool parse(int argc, char** argv, Options* o, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") return false;
    // Flags: no value. The eval's switches of the same name take 0 or 1, which here would be read
    // as the next option: refused by name.
    if (k == "--dilated-votes" || k == "--refit-tilt") {
      if (i + 1 < argc && (std::string(argv[i + 1]) == "0" || std::string(argv[i + 1]) == "1")) {
        *error = k + " is a flag: it takes no value, not '" + argv[i + 1] + "'";
        return false;
      }
      LocalizerConfig& c = o->locate.localizer;
      *(k == "--dilated-votes" ? &c.vote_table_dilated : &c.refit_tilt_before_ranking) = true;
      continue;
    }
    if (i + 1 >= argc) {
      *error = k + " needs a value";
      return false;
    }
    const std::string v = argv[++i];
    bool taken = false;
    if (!parseModelOption(k, v, o, &taken, error)) return false;
    if (taken) continue;
    if (k == "--db") o->db.path = v;
    else if (k == "--near") {
      if (!io::parseLocateNear(v, &o->db, error)) return false;
    } else if (k == "--radius") {
      o->db.radius_m = std::atof(v.c_str());
      if (!(o->db.radius_m >= 0)) {
        *error = "--radius wants metres >= 0";
        return false;
      }
    }
    else if (k == "--frames") o->frames = v;
    else if (k == "--ahrs") o->ahrs = v;
    else if (k == "--out") o->out = v;
    else if (k == "--overlay") o->overlay_dir = v;
    else if (k == "--first") o->first = std::atoi(v.c_str());
    else if (k == "--last") o->last = std::atoi(v.c_str());
    else if (k == "--sweep") o->sweep = std::atoi(v.c_str());
    else if (k == "--verify-radius") o->locate.localizer.verify_radius_m = std::atof(v.c_str());
    else if (k == "--min-lines") o->locate.localizer.min_inliers = std::uint32_t(std::atoi(v.c_str()));
    else if (k == "--time-budget") o->locate.localizer.time_budget_ms = std::atof(v.c_str());
    else if (k == "--map-accuracy") {
      o->locate.localizer.map_sigma_m = std::atof(v.c_str());
      if (!(o->locate.localizer.map_sigma_m >= 0)) {
        *error = "--map-accuracy wants metres >= 0";
        return false;
      }
    }
    else if (k == "--heading-window") {
      const double deg = std::atof(v.c_str());
      if (!(deg >= 0 && deg <= 180)) {
        *error = "--heading-window wants degrees in [0, 180] (0: no compass)";
        return false;
      }
      o->locate.localizer.heading_window_rad = deg * 3.14159265358979 / 180.0;
    } else if (k == "--leave-line-out") {
      const double deg = std::atof(v.c_str());
      if (!(deg >= 0 && deg <= 180) || v.find_first_not_of("0123456789.") != std::string::npos) {
        *error = "--leave-line-out wants degrees in [0, 180] (0: off), not '" + v + "'";
        return false;
      }
      o->locate.localizer.single_leave_line_out_max_turn_rad = deg * 3.14159265358979 / 180.0;
    } else if (k == "--bases-per-line") {
      const int n = std::atoi(v.c_str());
      if (v != "0" && v != "1") {
        *error = "--bases-per-line wants 0 (no cap, the default) or 1 (each image line in one query basis)";
        return false;
      }
      o->locate.localizer.max_bases_per_query_line = std::uint32_t(n);
    } else if (k == "--map-sigma") {
      o->locate.localizer.covariance_map_sigma_m = std::atof(v.c_str());
      if (!(o->locate.localizer.covariance_map_sigma_m >= 0)) {
        *error = "--map-sigma wants metres >= 0";
        return false;
      }
    } else if (k == "--classify")
      o->locate.vertical_lines.classify = std::atoi(v.c_str()) != 0;
    else if (k == "--lines") {
      if (v != "corners" && v != "segments" && v != "both") {
        *error = "--lines wants corners, segments or both";
        return false;
      }
      o->locate.lines = v == "corners" ? io::QueryLineSource::kCornerFeatures
                        : v == "segments" ? io::QueryLineSource::kGravitySegments
                                          : io::QueryLineSource::kBoth;
    }
    else if (k == "--intrinsics") {
      if (!io::parseIntrinsics(v, &o->intrinsics, error)) return false;
      o->intrinsics_set = true;
    } else if (k == "--similarity") {
      if (v != "ncc" && v != "coverage") {
        *error = "--similarity wants ncc or coverage";
        return false;
      }
      o->locate.localizer.similarity = v == "ncc" ? SeriesSimilarity::kNcc : SeriesSimilarity::kCoverage;
    } else if (k == "--sweep-resection") {
      if (!pickOne(k, v, "one", "all", &o->locate.localizer.sweep_all_frames, error)) return false;
    } else if (k == "--sweep-vp") {
      if (!pickOne(k, v, "0", "1", &o->locate.localizer.sweep_vanishing_points, error)) return false;
    } else if (k == "--unfixed-frames") {
      if (!pickOne(k, v, "refuse", "unposed", &o->locate.localizer.sweep_unfixed_frames_unposed, error))
        return false;
    } else if (k == "--method") {
      if (v != "conventional" && v != "enhanced") {
        *error = "--method wants conventional or enhanced";
        return false;
      }
      o->method = v == "enhanced" ? LocateMethod::kEnhanced : LocateMethod::kConventional;
      o->method_set = true;
    } else {
      *error = "unknown option " + k;
      return false;
    }
  }
  if (o->db.path.empty() || o->frames.empty() || o->ahrs.empty() || o->out.empty() || !o->intrinsics_set) {
    *error = "--db, --intrinsics, --frames, --ahrs and --out are required";
    return false;
  }
  if (o->sweep < 1) {
    *error = "--sweep wants K >= 1";
    return false;
  }
  const io::UnpairedKey unpaired = io::unpairedKey(o->locate.localizer);
  if (unpaired.key != nullptr) {
    const bool climb = std::string(unpaired.key) == "outline_climb_step_rad";
    *error = flagName(unpaired.key) + " needs " + flagsWithValues(unpaired.needs) +
             (climb ? " (the climb is a step of those tests)" : " (the climb it measures)");
    return false;
  }
  if (io::needsScene(o->locate.localizer) && o->models.empty()) {
    *error = flagName(io::sceneKey(o->locate.localizer)) +
             " needs --model FILE (the database's model, as given to mapfix-db: the check looks at it from "
             "the pose)";
    return false;
  }
  if (o->models.empty() && o->up_set) {
    *error = "--up is the up axis of --model FILE; give the model too";
    return false;
  }
  if (!o->method_set && o->sweep > 1) o->method = LocateMethod::kEnhanced;
  return true;
}

// `index`: the frame's place in its sweep; its own covariance when the localizer gave one (every
// located sweep by default, LocalizerConfig::sweep_frame_covariances), else the reference frame's.
void writeRow(std::FILE* out, int frame, const io::LocateOutcome& r, const Pose* pose, std::size_t index) {
  std::fprintf(out, "%d,%s", frame, pose != nullptr ? "located" : "rejected");
  // A frame of a located sweep left without a pose (--unfixed-frames unposed) says why.
  const char* reason =
      ok(r.result.status) && pose == nullptr ? "the frame's attitude is not fixed" : r.result.reason;
  const Pose p = pose != nullptr ? *pose : Pose();
  for (int row = 0; row < 3; ++row) {
    std::fprintf(out, ",%.10g,%.10g,%.10g,%.10g", p.rotation(row, 0), p.rotation(row, 1), p.rotation(row, 2),
                 p.translation(row));
  }
  const Span<const Matrix6d> frame_covariances = r.result.frame_covariances;
  const PoseStdDev sd =
      poseStdDev(p, index < frame_covariances.size() ? frame_covariances[index] : r.result.covariance);
  std::fprintf(out, ",%.4f,\"%s\",%u,%u,%u,%u,%zu,%.3f,%.3f,%.4g,%.4g,%.3f\n", r.result.score(), reason,
               r.result.view, r.result.inliers, r.result.expected, r.result.runner_up, r.query_lines,
               r.features_ms, r.locate_ms, sd.position_3d_m,
               sd.rotation_camera_rad.maxCoeff() * 180.0 / 3.14159265358979, r.result.rms_px);
}

bool writeOverlay(const std::string& dir, int number, ConstImageU8 image, std::uint32_t frame,
                  const io::FrameLocator& locator, const LocateDb& db, const io::LocateOutcome& r,
                  const Pose* pose, std::string* error) {
  char name[32];
  std::snprintf(name, sizeof name, "/overlay_%04d.png", number);
  return apps::writeLocateOverlay(dir + name, image, frame, locator, db, r, pose, error);
}

// --model: loaded on the database's up axis (--up, when given, must be it) and checked against the
// database's lines; attached to the locator when the settings ask the image about a pose.
bool loadDatabaseModel(const Options& o, const LocateDb& db, io::SceneData* scene, std::string* error) {
  if (o.up_set && o.up != db.up) {
    *error = std::string("--up ") + upAxisString(o.up) + ": the database was built with --up " +
             upAxisString(db.up) + " (leave --up out to take the database's)";
    return false;
  }
  io::ModelLoadOptions load;
  load.scene.up = upVector(db.up);
  io::LoadError le;
  if (!io::loadModel(o.models, load, scene, &le)) return *error = "--model: " + le.toString(), false;
  if (!io::checkSceneFitsDb(db, scene->view(), error)) return *error = "--model: " + *error, false;
  return true;
}

// The evaluation's `--edge-check 1` means ratio 1.5; here the number is the ratio itself, and below
// 1.5 it has not been measured to keep wrong poses out.
void warnEdgeCheckRatio(double ratio) {
  if (ratio > 0 && ratio < kMeasuredEdgeCheckRatio)
    std::fprintf(
        stderr,
        "mapfix-locate: warning: --edge-check %g is below %g, the ratio measured on Castle-simu (a block "
        "frame at 1.48 is then located 0.39 m off, its covariance overconfident; "
        "mapfix-locate-eval's --edge-check 1 means %g)\n",
        ratio, kMeasuredEdgeCheckRatio, kMeasuredEdgeCheckRatio);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string error;
  if (!parse(argc, argv, &o, &error)) {
    if (!error.empty()) std::fprintf(stderr, "mapfix-locate: %s\n", error.c_str());
    std::fprintf(stderr, "%s", kUsage);
    return error.empty() ? 0 : 2;
  }
  if (!o.overlay_dir.empty() && !apps::prepareOverlayDir(o.overlay_dir, &error)) {
    std::fprintf(stderr, "mapfix-locate: %s\n", error.c_str());
    return 1;
  }
  io::LoadedLocateDb db;
  io::LocateTileReport tiles;
  std::vector<io::FrameRef> frames;
  std::vector<io::AhrsSample> ahrs;
  io::GreyImage first;
  if (!io::loadLocateDbSource(o.db, &db, &tiles, &error) ||
      !io::listFrames(o.frames, o.first, o.last, &frames, &error) ||
      !io::loadAhrsCsv(o.ahrs, &ahrs, &error) || frames.empty() ||
      !io::readGrey(frames[0].path, &first, &error)) {
    std::fprintf(stderr, "mapfix-locate: %s\n", error.empty() ? "no frames" : error.c_str());
    return 1;
  }
  if (tiles.tiled) std::printf("mapfix-locate: %s\n", tiles.summary().c_str());
  warnEdgeCheckRatio(o.locate.localizer.edge_check_ratio);
  Intrinsics k = o.intrinsics;
  k.width = first.width;
  k.height = first.height;
  io::SceneData scene;  // --model: outlives the locator, which sees it
  if (!o.models.empty() && !loadDatabaseModel(o, db.db, &scene, &error)) {
    std::fprintf(stderr, "mapfix-locate: %s\n", error.c_str());
    return 1;
  }
  io::FrameLocator locator;
  if (!locator.init(db.db, k, o.locate, &error) ||
      (io::needsScene(o.locate.localizer) && !locator.useScene(scene.view(), &error))) {
    std::fprintf(stderr, "mapfix-locate: %s\n", error.c_str());
    return 1;
  }
  std::FILE* out = std::fopen(o.out.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "mapfix-locate: cannot write %s\n", o.out.c_str());
    return 1;
  }
  std::fprintf(out,
               "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,score,reason,view,inliers,expected,"
               "runner_up,query_lines,features_ms,locate_ms,pos_std_m,rot_std_deg,rms_px\n");
  int located = 0, rejected = 0;
  for (std::size_t s = 0; s < frames.size(); s += std::size_t(o.sweep)) {
    std::vector<io::GreyImage> images(std::min(frames.size() - s, std::size_t(o.sweep)));
    std::vector<ConstImageU8> views;
    std::vector<RollPitchYaw> attitudes;
    for (std::size_t i = 0; i < images.size(); ++i) {
      const io::FrameRef& f = frames[s + i];
      const io::AhrsSample* a = nullptr;
      for (const io::AhrsSample& sample : ahrs) a = sample.frame == f.number ? &sample : a;
      if (a == nullptr || !io::readGrey(f.path, &images[i], &error)) {
        std::fprintf(stderr, "mapfix-locate: frame %d: %s\n", f.number,
                     a == nullptr ? "no AHRS sample" : error.c_str());
        std::fclose(out);
        return 1;
      }
      views.push_back(images[i].view());
      attitudes.push_back(a->rpy_rad);
    }
    io::LocateOutcome r;
    if (!locator.locate(views, attitudes, o.method, &r, &error)) {
      std::fprintf(stderr, "mapfix-locate: frame %d: %s\n", frames[s].number, error.c_str());
      std::fclose(out);
      return 1;
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
      const bool posed = ok(r.result.status) && r.result.framePosed(i);
      writeRow(out, frames[s + i].number, r, posed ? &r.frame_poses[i] : nullptr, i);
      (posed ? located : rejected) += 1;
      if (!o.overlay_dir.empty() &&
          !writeOverlay(o.overlay_dir, frames[s + i].number, views[i], std::uint32_t(i), locator, db.db, r,
                        posed ? &r.frame_poses[i] : nullptr, &error)) {
        std::fprintf(stderr, "mapfix-locate: frame %d: --overlay: %s\n", frames[s + i].number, error.c_str());
        std::fclose(out);
        return 1;
      }
    }
  }
  std::fclose(out);
  std::printf("mapfix-locate: %zu frames: located %d, rejected %d -> %s\n", frames.size(), located, rejected,
              o.out.c_str());
  return 0;
}
