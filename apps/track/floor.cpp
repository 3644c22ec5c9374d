// mapfix-track-floor: how close to the truth can any tracker get on a perturbed map? Per frame of
// a ground-truth CSV: (1) the "ideal floor", the P2L pose on the perturbed map's 3D lines fitted
// to the exact map's lines projected at the true pose (every visible line, perfect matches, no
// image noise), with and without the per-line map weighting the tracker uses; (2) with --frames,
// the tracker started at the true pose on each frame (its own matching and refinement, one frame
// long). docs/TRACKER.md "Imperfect maps: where the error comes from".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "mapfix/io/eval.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/tracker_config_file.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix::apps {
namespace {

const char kUsage[] =
    "usage: mapfix-track-floor --exact MODEL --perturbed MODEL --truth GT.csv --intrinsics fx,fy,cx,cy\n"
    "                          --size WxH [--up AXIS] [--map-sigma M] [--frames PATTERN] [--config FILE]\n"
    "  MODEL: .obj or .cao; the perturbed map is a copy of the exact one with its vertices moved (same\n"
    "  vertices, same order). GT.csv: frame,r11,r12,r13,tx,...,tz (camera_T_model). --map-sigma: the\n"
    "  map's error in metres for the tracker's per-line weighting (default 0.25). --frames: images\n"
    "  (pattern with one integer conversion, or a directory) with one per frame of the truth; adds the\n"
    "  tracker started at the truth. Per-frame CSV on stdout, summary on stderr.\n";

// A number with nothing after it, or false.
bool parseNumber(const std::string& text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && end != nullptr && *end == '\0';
}

// "WxH", both in [1, 8192] (larger would only exhaust memory in the depth buffer).
bool parseSize(const std::string& text, int* width, int* height) {
  int n = 0;
  return std::sscanf(text.c_str(), "%dx%d%n", width, height, &n) == 2 && n == int(text.size()) &&
         *width >= 1 && *height >= 1 && *width <= 8192 && *height <= 8192;
}

struct Args {
  std::string exact, perturbed, truth, frames, config, intrinsics, size;
  UpAxis up = UpAxis::kPosZ;
  double map_sigma_m = 0.25;
  int width = 0, height = 0;
};

bool parseArgs(int argc, char** argv, Args* a, std::string* error) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    // The options that take a path or a text as it is.
    const std::pair<const char*, std::string*> kTextOptions[] = {
        {"--exact", &a->exact},   {"--perturbed", &a->perturbed}, {"--truth", &a->truth},
        {"--frames", &a->frames}, {"--config", &a->config},       {"--intrinsics", &a->intrinsics},
        {"--size", &a->size}};
    const auto text = std::find_if(std::begin(kTextOptions), std::end(kTextOptions),
                                   [&](const auto& option) { return flag == option.first; });
    if (text != std::end(kTextOptions))
      *text->second = value;
    else if (flag == "--map-sigma") {
      if (!parseNumber(value, &a->map_sigma_m) || !(a->map_sigma_m > 0.0 && a->map_sigma_m < 1e3))
        return (*error = "--map-sigma wants a positive number of metres, got '" + value + "'", false);
    } else if (flag == "--up") {
      const Result<UpAxis> up = parseUpAxis(value.c_str());
      if (!up.ok()) return (*error = "bad --up " + value, false);
      a->up = *up;
    } else {
      return (*error = "unknown option " + flag, false);
    }
  }
  if (argc % 2 == 0) return (*error = "an option lacks its value", false);
  if (a->exact.empty() || a->perturbed.empty() || a->truth.empty() || a->intrinsics.empty() ||
      a->size.empty()) {
    return (*error = "--exact, --perturbed, --truth, --intrinsics and --size are required", false);
  }
  if (!parseSize(a->size, &a->width, &a->height))
    return (*error = "--size wants WxH, each in [1, 8192], got '" + a->size + "'", false);
  return true;
}

bool load(const std::string& path, UpAxis up, io::SceneData* scene, std::string* error) {
  io::ModelLoadOptions o;
  o.scene.up = upVector(up);
  io::LoadError le;
  if (io::loadModel({io::ModelFile{path}}, o, scene, &le)) return true;
  *error = le.toString();
  return false;
}

// The floor compares the two maps vertex by vertex: the perturbed one must be a moved copy.
bool consistent(const io::SceneData& exact, const io::SceneData& pert, const std::vector<io::TruthRow>& truth,
                std::string* error) {
  if (truth.empty()) return (*error = "the truth has no frames", false);
  if (exact.edges.empty()) return (*error = "the exact map has no edges", false);
  if (pert.vertices.size() == exact.vertices.size()) return true;
  *error = "the perturbed map (" + std::to_string(pert.vertices.size()) +
           " vertices) is not a perturbed copy of " + "the exact map (" +
           std::to_string(exact.vertices.size()) + " vertices)";
  return false;
}

// The perturbed map's edge for each exact edge (same vertex pair), or -1.
std::vector<int> edgeMap(const io::SceneData& exact, const io::SceneData& perturbed) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> index;
  for (std::size_t i = 0; i < perturbed.edges.size(); ++i) {
    const ModelEdge& e = perturbed.edges[i];
    index[{std::min(e.vertex[0], e.vertex[1]), std::max(e.vertex[0], e.vertex[1])}] = int(i);
  }
  std::vector<int> out(exact.edges.size(), -1);
  for (std::size_t i = 0; i < exact.edges.size(); ++i) {
    const ModelEdge& e = exact.edges[i];
    const auto it = index.find({std::min(e.vertex[0], e.vertex[1]), std::max(e.vertex[0], e.vertex[1])});
    if (it != index.end()) out[i] = it->second;
  }
  return out;
}

// The perturbed point of an exact edge's point: same parameter along the edge.
Eigen::Vector3d perturbedPoint(const ModelEdge& exact, const ModelEdge& pert, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = exact.p_model[1] - exact.p_model[0];
  const double s = d.dot(p - exact.p_model[0]) / d.squaredNorm();
  const bool same = (pert.vertex[0] == exact.vertex[0]);
  const Eigen::Vector3d a = same ? pert.p_model[0] : pert.p_model[1],
                        b = same ? pert.p_model[1] : pert.p_model[0];
  return a + s * (b - a);
}

struct FloorFrame {
  int lines = 0, blocks = 0;
  double subset_m = std::nan("");  // the weighted floor over the edges the tracker matched
  Eigen::Vector3d weighted_camera = Eigen::Vector3d::Zero();  // its centre error, camera frame
  double weighted_m = std::nan(""), weighted_deg = std::nan(""), plain_m = std::nan(""),
         exact_m = std::nan("");
};

struct Floor {
  Camera camera;
  std::vector<std::uint8_t> memory;
  VisibleLines visible_lines;
  std::vector<VisibleSegment> visible_memory = std::vector<VisibleSegment>(4096);
  ExternalVector<VisibleSegment> visible;
  P2lResection p2l;
  double map_sigma_m = 0.0;
  Eigen::Vector3d last_error_camera = Eigen::Vector3d::Zero();
  double last_position_std_m = std::nan("");  // the last fit's a priori camera-centre std (nan: none)

  // Do `edges` fix the pose as the tracker would ask of them? At least the distinct lines it needs
  // with the true pose's segments in view (TrackerConfig::linesNeeded), and the unweighted fit's
  // camera centre within its max_relative_position_std of the distance at the image-noise sigma
  // the weighted fit gives a line point (0.5 px). Three or four
  // lines, or lines that leave a direction free, give a least-squares pose anywhere along it (the
  // corridor's frame 23 was 57 m off).
  bool determined(const io::SceneData& exact, const io::SceneData& pert, const std::vector<int>& map,
                  const Pose& truth, const std::set<std::uint32_t>& edges, const TrackerConfig& config) {
    int n = 0;
    (void)fit(exact, pert, map, truth, true, false, &n, &edges);
    const double distance = std::max(truth.translation.norm(), 1e-3);
    return n >= config.linesNeeded(visible.size()) && std::isfinite(last_position_std_m) &&
           0.5 * last_position_std_m <= config.max_relative_position_std * distance;
  }

  bool init(const Intrinsics& k, UpAxis up) {
    camera = Camera(k);
    visible.bind(Span<VisibleSegment>(visible_memory.data(), visible_memory.size()));
    VisibleLinesConfig vc;
    vc.up_model = upVector(up);
    memory.resize(VisibleLines::arenaBytes(k, vc) + (std::size_t(64) << 20));
    Arena arena(memory.data(), memory.size());
    ResectionOptions ro = TrackerConfig::defaultResectionOptions();
    ro.loss = RobustLoss::kNone;
    ro.a_priori_variance = true;  // the covariance says how well the lines fix the pose (determined())
    return ok(visible_lines.init(camera, vc, &arena)) && ok(p2l.init(arena, 8192, 4096, ro));
  }

  // P2L on `use_perturbed` lines against the exact lines' images; position and rotation error.
  std::pair<double, double> fit(const io::SceneData& exact, const io::SceneData& pert,
                                const std::vector<int>& map, const Pose& truth, bool use_perturbed,
                                bool weighted, int* lines_out,
                                const std::set<std::uint32_t>* only = nullptr) {
    std::vector<Line3> lines;
    std::vector<LinePointObservation> points;
    const double f = camera.intrinsics().fx;
    for (const VisibleSegment& v : visible) {
      if (map[v.edge] < 0 || (only != nullptr && only->count(v.edge) == 0)) continue;
      const ModelEdge& e = exact.edges[v.edge];
      const ModelEdge& p = pert.edges[std::size_t(map[v.edge])];
      const Eigen::Vector3d a = use_perturbed ? perturbedPoint(e, p, v.p_model[0]) : v.p_model[0];
      const Eigen::Vector3d b = use_perturbed ? perturbedPoint(e, p, v.p_model[1]) : v.p_model[1];
      Result<Line3> l = Line3::fromTwoPoints(a, b);
      if (!l.ok() || (v.uv[1] - v.uv[0]).norm() < 12.0) continue;
      const double depth = truth.apply(0.5 * (a + b)).z(), map_px = f * map_sigma_m / depth;
      const double sigma = weighted ? std::sqrt(0.25 + 2.0 * map_px * map_px) : 1.0;
      for (const Eigen::Vector2d& uv : v.uv) points.push_back({uv, std::uint32_t(lines.size()), sigma});
      lines.push_back(*l);
    }
    *lines_out = int(lines.size());
    last_position_std_m = std::nan("");
    if (lines.size() < 3) return {std::nan(""), std::nan("")};
    const ResectionResult r =
        p2l.solve(camera, Span<const Line3>(lines.data(), lines.size()),
                  Span<const LinePointObservation>(points.data(), points.size()), truth);
    if (!r.camera_T_model.isFinite()) return {std::nan(""), std::nan("")};
    if (r.ok()) last_position_std_m = r.std_dev.position_3d_m;
    // The centre error in the true camera frame (x right, y down, z along the optical axis).
    last_error_camera = truth.rotation * (r.camera_T_model.originOfInverse() - truth.originOfInverse());
    return {positionError(r.camera_T_model, truth), rotationErrorRad(r.camera_T_model, truth) * 180.0 / M_PI};
  }

  FloorFrame frame(const io::SceneData& exact, const io::SceneData& pert, const std::vector<int>& map,
                   const Pose& truth) {
    FloorFrame out;
    if (!ok(visible_lines.compute(exact.view(), truth, &visible))) return out;
    std::set<std::string> blocks;
    for (const VisibleSegment& v : visible) {
      const std::uint32_t face = exact.edges[v.edge].face[0];
      if (face != kNoFace && face < exact.face_names.size()) blocks.insert(exact.face_names[face]);
    }
    out.blocks = int(blocks.size());
    int n = 0;
    std::tie(out.weighted_m, out.weighted_deg) = fit(exact, pert, map, truth, true, true, &out.lines);
    out.weighted_camera = last_error_camera;
    out.plain_m = fit(exact, pert, map, truth, true, false, &n).first;
    out.exact_m = fit(exact, pert, map, truth, false, false, &n).first;
    return out;
  }
};

double rms(const std::vector<double>& v) {
  double s = 0.0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) s += x * x, ++n;
  }
  return n > 0 ? std::sqrt(s / n) : std::nan("");
}

// The tracker on the perturbed map, started at the truth for every frame: its candidate's error.
struct AtTruth {
  TrackerConfig config;
  std::vector<std::uint8_t> memory;
  std::unique_ptr<Tracker> tracker = std::make_unique<Tracker>();
  std::vector<io::FrameRef> frames;

  bool init(const Args& a, const Intrinsics& k, const io::SceneData& pert,
            const std::vector<io::TruthRow>& truth, std::string* error) {
    if (!a.config.empty() && !io::loadTrackerConfig(a.config, &config, error)) return false;
    config.visible.up_model = upVector(a.up);
    config.ekf.level_R_model = levelRModel(a.up);
    memory.resize(Tracker::arenaBytes(config, k));
    Arena arena(memory.data(), memory.size());
    if (!ok(tracker->init(config, Camera(k), pert.view(), arena))) return (*error = "tracker init", false);
    if (!io::listFrames(a.frames, 0, -1, &frames, error)) return false;
    // Every truth frame needs its image, or its tracker columns would repeat the previous frame's.
    std::set<int> numbers;
    for (const io::FrameRef& f : frames) numbers.insert(f.number);
    for (const io::TruthRow& t : truth) {
      if (numbers.count(int(t.frame)) == 0) {
        *error = "frame " + std::to_string(t.frame) + " of the truth has no image in --frames " + a.frames +
                 " (" + std::to_string(frames.size()) + " listed)";
        return false;
      }
    }
    return true;
  }

  // Position error of the candidate (nan when none), its model-line count and status.
  bool frame(int number, const Pose& truth, double* err_m, TrackOutput* out, std::string* error) {
    const io::FrameRef* ref = nullptr;
    for (const io::FrameRef& f : frames) ref = f.number == number ? &f : ref;
    io::GreyImage g;
    if (ref == nullptr) return (*error = "no image", false);  // init() checked: cannot happen
    if (!io::readGrey(ref->path, &g, error)) return false;
    const std::int64_t t_us = std::int64_t(number) * 33333;
    if (!ok(tracker->start(t_us, truth, startCovariance(config, truth)))) return (*error = "start", false);
    TrackInput in;
    in.image = ConstImageU8(g.pixels.data(), g.width, g.height);
    in.t_us = t_us;
    if (!ok(tracker->track(in, out))) return (*error = "track", false);
    *err_m = positionError(out->candidate, truth);
    return true;
  }
};

int run(const Args& a) {
  std::string error;
  io::SceneData exact, pert;
  Intrinsics k;
  std::vector<io::TruthRow> truth;
  if (!load(a.exact, a.up, &exact, &error) || !load(a.perturbed, a.up, &pert, &error) ||
      !io::parseIntrinsics(a.intrinsics, &k, &error) || !io::readTruthCsv(a.truth, &truth, &error)) {
    std::fprintf(stderr, "mapfix-track-floor: %s\n", error.c_str());
    return 1;
  }
  k.width = a.width, k.height = a.height;
  if (!consistent(exact, pert, truth, &error)) {
    std::fprintf(stderr, "mapfix-track-floor: %s\n", error.c_str());
    return 1;
  }
  const std::vector<int> map = edgeMap(exact, pert);
  std::vector<std::uint32_t> pert_to_exact(pert.edges.size(), 0xFFFFFFFFu);
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[i] >= 0) pert_to_exact[std::size_t(map[i])] = std::uint32_t(i);
  }
  Floor floor;
  floor.map_sigma_m = a.map_sigma_m;
  AtTruth at;
  if (!floor.init(k, a.up) || (!a.frames.empty() && !at.init(a, k, pert, truth, &error))) {
    std::fprintf(stderr, "mapfix-track-floor: init: %s\n", error.c_str());
    return 1;
  }
  std::printf(
      "frame,visible_lines,blocks,floor_weighted_m,floor_x_m,floor_y_m,floor_z_m,floor_weighted_deg,floor_"
      "plain_m,exact_lines_m,"
      "floor_matched_lines_m,tracker_at_truth_m,tracker_lines,tracker_status\n");
  std::vector<double> weighted, plain, tracked, subset;
  int all_matches = 0, all_wrong = 0, undetermined = 0;
  for (const io::TruthRow& t : truth) {
    const FloorFrame f = floor.frame(exact, pert, map, t.camera_T_model);
    double at_m = std::nan("");
    TrackOutput out;
    if (!a.frames.empty() && !at.frame(int(t.frame), t.camera_T_model, &at_m, &out, &error)) {
      std::fprintf(stderr, "mapfix-track-floor: frame %lld: %s\n", (long long)t.frame, error.c_str());
      return 1;
    }
    double subset_m = std::nan("");
    if (!a.frames.empty()) {
      std::set<std::uint32_t> edges;
      int matches = 0, wrong = 0;
      const Span<const VisibleSegment> vis = at.tracker->visibleSegments();
      for (const LineMatch& m : at.tracker->matches()) {
        if (m.model >= vis.size()) continue;
        const std::uint32_t e = pert_to_exact[vis[m.model].edge];
        edges.insert(e);
        // Is the image segment on the exact edge's image (at the truth)? Else a wrong association.
        Eigen::Vector2d pa, pb;
        const ModelEdge& ex = exact.edges[e];
        if (!floor.camera.project(t.camera_T_model.apply(ex.p_model[0]), &pa, 0.01) ||
            !floor.camera.project(t.camera_T_model.apply(ex.p_model[1]), &pb, 0.01))
          continue;
        const Eigen::Vector2d u = (pb - pa).normalized(), nrm(-u.y(), u.x());
        const LineSegment& seg = at.tracker->segments()[m.image];
        const double off = std::max(std::abs(nrm.dot(seg.p0 - pa)), std::abs(nrm.dot(seg.p1 - pa)));
        ++matches;
        if (off > 2.0) ++wrong;
      }
      int n = 0;
      if (floor.determined(exact, pert, map, t.camera_T_model, edges, at.config)) {
        subset_m = floor.fit(exact, pert, map, t.camera_T_model, true, true, &n, &edges).first;
      } else {
        ++undetermined;
      }
      all_matches += matches;
      all_wrong += wrong;
    }
    std::printf("%lld,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.2g,%.4f,%.4f,%d,%s\n", (long long)t.frame,
                f.lines, f.blocks, f.weighted_m, f.weighted_camera.x(), f.weighted_camera.y(),
                f.weighted_camera.z(), f.weighted_deg, f.plain_m, f.exact_m, subset_m, at_m,
                out.inlier_lines > 0 ? out.inlier_lines : out.matched_segments, trackStatusName(out.status));
    weighted.push_back(f.weighted_m);
    plain.push_back(f.plain_m);
    tracked.push_back(at_m);
    subset.push_back(subset_m);
  }
  std::fprintf(
      stderr,
      "mapfix-track-floor: %zu frames: rms floor (all lines, map-weighted) %.4f m, unweighted %.4f m, "
      "on the tracker's matched lines %.4f m (%d frames left out: too few lines or not determined), "
      "tracker at truth %.4f m\n",
      truth.size(), rms(weighted), rms(plain), rms(subset), undetermined, rms(tracked));
  std::fprintf(
      stderr,
      "mapfix-track-floor: the tracker's matches: %d, %d of them more than 2 px off their edge's image\n",
      all_matches, all_wrong);
  return 0;
}

}  // namespace
}  // namespace mapfix::apps

int main(int argc, char** argv) {
  mapfix::apps::Args args;
  std::string error;
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(mapfix::apps::kUsage, stdout);
    return 0;
  }
  if (!mapfix::apps::parseArgs(argc, argv, &args, &error)) {
    std::fprintf(stderr, "mapfix-track-floor: %s\n%s", error.c_str(), mapfix::apps::kUsage);
    return 2;
  }
  return mapfix::apps::run(args);
}
