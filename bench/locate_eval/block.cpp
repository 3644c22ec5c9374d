// The outdoor case of issue 7: a street block of six buildings whose facades carry pilasters (the
// vertical lines), two of them identical twins, the map off by 0.2 m per block; single frames
// (conventional hashing against facade views) and 8-frame yaw sweeps (both methods against
// panoramic grid views in the street), rendered by the core rasterizer. A located query is
// right within 0.5 m / 2 deg; anything else located is a confident wrong pose. The twins must be
// refused as ambiguous or told apart by what else is in view.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "block_corners.hpp"
#include "block_map_error.hpp"
#include "block_truth.hpp"
#include "eval.hpp"
#include "mapfix/io/auto_start.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "matched_lines.hpp"
#include "nees.hpp"

namespace mapfix::locate_eval {

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;

struct Building {
  const char* name;
  double x0, x1, height;
  bool north_side;                // its facade faces the street from the north (y = 0), else from y = -28
  std::vector<double> pilasters;  // along the facade, from x0
};

// North side: B1 and its twin B3 (the same 20 m facade), B2 between; south side: B4-B6.
const std::vector<Building>& buildings() {
  static const std::vector<Building> b = {
      {"B1", 0, 20, 15, true, {2, 5, 11, 14, 18}},  {"B2", 26, 36, 9, true, {1.5, 4, 8.5}},
      {"B3", 42, 62, 15, true, {2, 5, 11, 14, 18}}, {"B4", 0, 15, 12, false, {1.5, 4, 9, 12.5}},
      {"B5", 22, 44, 18, false, {2, 6, 8, 14, 20}}, {"B6", 50, 60, 7, false, {3, 7}}};
  return b;
}

constexpr double kNorthFacadeY = 0.0, kSouthFacadeY = -28.0, kDepth = 12.0;

Eigen::Vector3d lo(const Building& b) {
  return {b.x0, b.north_side ? kNorthFacadeY : kSouthFacadeY - kDepth, 0.0};
}
Eigen::Vector3d hi(const Building& b) {
  return {b.x1, b.north_side ? kNorthFacadeY + kDepth : kSouthFacadeY, b.height};
}

void addBuildings(io::SimMesh* mesh, std::uint16_t wall, std::uint16_t pilaster) {
  for (const Building& b : buildings()) {
    mesh->beginGroup(b.name);
    mesh->addBox(lo(b), hi(b), wall);
    for (double x : b.pilasters) {  // 0.6 m wide, 0.4 m out of the facade, full height
      const double y0 = b.north_side ? kNorthFacadeY - 0.4 : kSouthFacadeY;
      mesh->addBox(Eigen::Vector3d(b.x0 + x - 0.3, y0, 0),
                   Eigen::Vector3d(b.x0 + x + 0.3, y0 + 0.4, b.height), pilaster);
    }
  }
}

// Rendered only: a textured street and dark windows between the pilasters (clutter).
void addClutter(io::SimMesh* mesh, std::uint16_t ground, std::uint16_t window) {
  mesh->beginGroup("street");
  mesh->addBox(Eigen::Vector3d(-40, -70, -0.2), Eigen::Vector3d(100, 40, 0.0), ground);
  for (const Building& b : buildings()) {
    mesh->beginGroup("windows");
    const double y = b.north_side ? kNorthFacadeY - 0.05 : kSouthFacadeY;
    for (double z = 2.0; z + 1.5 < b.height; z += 3.5) {
      for (double x = b.x0 + 0.8; x + 1.2 < b.x1; x += 2.6)
        mesh->addBox({x, y, z}, {x + 1.0, y + 0.05, z + 1.4}, window);
    }
  }
}

// The building a ray from `eye` along `dir` hits first (-1: none): the slab test on the boxes.
int buildingHit(const Eigen::Vector3d& eye, const Eigen::Vector3d& dir) {
  int best = -1;
  double best_t = 1e9;
  for (std::size_t k = 0; k < buildings().size(); ++k) {
    const Eigen::Vector3d a = lo(buildings()[k]), b = hi(buildings()[k]);
    double t0 = 0, t1 = 1e9;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(dir[i]) < 1e-12) {
        if (eye[i] < a[i] || eye[i] > b[i]) t0 = 2e9;
        continue;
      }
      double u = (a[i] - eye[i]) / dir[i], v = (b[i] - eye[i]) / dir[i];
      if (u > v) std::swap(u, v);
      t0 = std::max(t0, u);
      t1 = std::min(t1, v);
    }
    if (t0 <= t1 && t0 < best_t) {
      best_t = t0;
      best = int(k);
    }
  }
  return best;
}

// The true block's vertical edges: each building's four corners and each pilaster's four edges.
std::vector<TrueEdge> trueEdges() {
  std::vector<TrueEdge> edges;
  for (std::size_t k = 0; k < buildings().size(); ++k) {
    const Building& b = buildings()[k];
    const int twin = k == 0 ? 2 : k == 2 ? 0 : -1;
    const auto add = [&](double x, double y) {
      edges.push_back(TrueEdge{{x, y, 0.0}, {x, y, b.height}, int(k), twin, x - b.x0});
    };
    for (double y : {lo(b).y(), hi(b).y()}) add(b.x0, y), add(b.x1, y);
    for (double x : b.pilasters) {
      const double y0 = b.north_side ? kNorthFacadeY - 0.4 : kSouthFacadeY;
      for (double y : {y0, y0 + 0.4}) add(b.x0 + x - 0.3, y), add(b.x0 + x + 0.3, y);
    }
  }
  return edges;
}

Eigen::Vector3d centreOf(const Pose& camera_T_model) {
  return -(camera_T_model.rotation.transpose() * camera_T_model.translation);
}

Eigen::Vector3d axisOf(const Pose& camera_T_model) { return camera_T_model.rotation.row(2).transpose(); }

Pose viewPose(const DbView& v) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = v.camera_T_model[i];
  return Pose::fromMatrix(m);
}

struct Query {
  std::vector<Pose> truth;
  std::vector<RollPitchYaw> ahrs;
  std::vector<io::GreyImage> images;
  int building = -1;  // single frames: what the optical axis hits
};

struct Stats {
  int queries = 0, place_ok = 0, located = 0, right = 0, wrong = 0, ambiguous = 0;
  int twins = 0;  // the runner-up (a distinct pose) has >= 80 % of the best's inliers
  int true_found = 0, true_total = 0, false_found = 0;
  std::vector<double> pos_err, rot_err, ms, vote_entries;
  NeesStats nees;
  void print(const char* name) const;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void Stats::print(const char* name) const {
  std::printf(
      "%s: correct place %d/%d, located %d (within 0.5 m / 2 deg: %d, confident wrong: %d), refused as "
      "ambiguous %d, runner-up >= 80 %% of the best %d",
      name, place_ok, queries, located, right, wrong, ambiguous, twins);
  if (true_total > 0) {
    std::printf(", true matches found %d/%d (%.0f %%), false matches %d", true_found, true_total,
                100.0 * true_found / true_total, false_found);
  }
  std::printf("; pose error median %.3f m / %.2f deg; locate median %.2f ms, max %.2f ms", median(pos_err),
              median(rot_err), median(ms), ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()));
  if (!vote_entries.empty() && *std::max_element(vote_entries.begin(), vote_entries.end()) > 0) {
    std::printf("; vote entries median %.1f M, max %.1f M", 1e-6 * median(vote_entries),
                1e-6 * *std::max_element(vote_entries.begin(), vote_entries.end()));
  }
  std::printf("\n");
  std::printf("%s: %s\n", name, nees.summary().c_str());
}

struct Renderer {
  RasterConfig config;
  std::vector<unsigned char> memory;
  Rasterizer raster;
  bool init(const Intrinsics& k) {
    config.intrinsics = k;
    config.supersample = 2;
    memory.resize(Rasterizer::arenaBytes(config));
    Arena arena(memory.data(), memory.size());
    return ok(raster.init(config, arena));
  }
};

bool renderQuery(Renderer* r, const io::SimScene& scene, Query* q) {
  for (const Pose& p : q->truth) {
    io::GreyImage image;
    image.width = r->config.intrinsics.width;
    image.height = r->config.intrinsics.height;
    image.pixels.assign(std::size_t(image.width) * std::size_t(image.height), 0);
    if (!ok(r->raster.render(scene.rendered.view(), scene.materialView(), p, scene.lighting, image.view())))
      return false;
    if (std::getenv("MAPFIX_LOCATE_DUMP") != nullptr) {  // /tmp/block_<n>.png for a look
      static int dumped = 0;
      io::Image png;
      png.width = image.width;
      png.height = image.height;
      png.channels = 1;
      png.maxval = 255;
      png.samples.assign(image.pixels.begin(), image.pixels.end());
      std::string ignored;
      (void)io::writeImage("/tmp/block_" + std::to_string(dumped++) + ".png", png, &ignored);
    }
    q->images.push_back(std::move(image));
  }
  return true;
}

// Scores a located (or refused) query against its truth; `points`: its all-frames resection's.
// True when it is located right.
// How far (degrees) a resected frame's tilt is from its AHRS gravity: the level frame's vertical
// under the resected rotation against the AHRS's (0 when the pose is the AHRS's up to a yaw).
double tiltOffAhrsDeg(const Pose& camera_T_model, const Eigen::Matrix3d& camera_R_level,
                      const Eigen::Matrix3d& level_R_model) {
  const Eigen::Matrix3d level_turn = camera_R_level.transpose() * camera_T_model.rotation * level_R_model.transpose();
  const double c = std::clamp((level_turn * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0);
  return std::acos(c) / kDeg;
}

bool score(const io::LocateOutcome& out, const Query& q, Span<const SweepControlPoint> points, Stats* s) {
  ++s->queries;
  s->ms.push_back(out.locate_ms);
  s->vote_entries.push_back(double(out.result.vote_entries));
  if (std::string(out.result.reason).rfind("ambiguous", 0) == 0) ++s->ambiguous;
  if (out.result.inliers > 0 && out.result.runner_up >= 0.8 * out.result.inliers) ++s->twins;
  if (!ok(out.result.status)) return false;
  ++s->located;
  double worst_pos = 0, worst_rot = 0;
  for (std::size_t f = 0; f < q.truth.size(); ++f) {
    if (!out.result.framePosed(f)) continue;  // --unfixed-frames unposed: that frame has no pose
    worst_pos = std::max(worst_pos, positionError(out.frame_poses[f], q.truth[f]));
    worst_rot = std::max(worst_rot, rotationErrorRad(out.frame_poses[f], q.truth[f]) / kDeg);
  }
  s->pos_err.push_back(worst_pos);
  s->rot_err.push_back(worst_rot);
  s->nees.add(out, q.truth, points);
  if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr) {
    // Which position refusal (max_position_std_m) would take it: the information form's std (the
    // one the refusal reads) against the reported covariance's (the reference frame's, and the most
    // doubtful posed frame's).
    const double reference = std::sqrt(out.result.covariance.topLeftCorner<3, 3>().trace());
    double reported_max = reference;
    for (std::size_t f = 0; f < out.result.frame_covariances.size(); ++f) {
      if (out.result.framePosed(f))
        reported_max = std::max(reported_max, std::sqrt(out.result.frame_covariances[f].topLeftCorner<3, 3>().trace()));
    }
    std::printf("block located: worst frame %.3f m / %.2f deg off; position std: refusal's %.3f m, reported %.3f m "
                "(reference frame), %.3f m (worst frame)\n",
                worst_pos, worst_rot, out.result.position_std_m, reference, reported_max);
  }
  const bool right = worst_pos <= 0.5 && worst_rot <= 2.0;
  ++(right ? s->right : s->wrong);
  return right;
}

// MAPFIX_LOCATE_DEBUG: a sweep's best and runner-up hypotheses against the truth, and where their
// consistent lines lie (the sweep tolerance, 3 x 0.004).
void debugSweep(const LocateDb& db, const LocateQuery& lq, const LocateResult& r, const LevelPose& truth,
                const Eigen::Matrix3d& level_R_model) {
  const Eigen::Vector3d c = truth.centreModel(level_R_model);
  const auto off = [&](const LevelPose& p) {
    std::printf("centre (%.1f, %.1f), %.2f m / %.1f deg from the truth", p.centreModel(level_R_model).x(),
                p.centreModel(level_R_model).y(), (p.centreModel(level_R_model) - c).norm(),
                std::abs(std::remainder(p.yaw_rad - truth.yaw_rad, kTwoPi)) / kDeg);
  };
  constexpr double kTolerance = 0.012;
  std::printf("  truth centre (%.1f, %.1f, %.1f); best view %u ", c.x(), c.y(), c.z(), r.view);
  off(r.level_pose);
  std::printf("\n");
  printSweepLineSpread("best", sweepLineSpread(db, lq, r.level_pose, r.view, level_R_model, kTolerance));
  printSweepLineSpread("truth in the best's view",
                       sweepLineSpread(db, lq, truth, r.view, level_R_model, kTolerance));
  if (r.runner_up == 0) return;
  std::printf("  runner-up view %u ", r.runner_up_view);
  off(r.runner_up_pose);
  std::printf("\n");
  const SweepLineSpread rival =
      sweepLineSpread(db, lq, r.runner_up_pose, r.runner_up_view, level_R_model, kTolerance);
  printSweepLineSpread("runner-up", rival);
  printSweepLineSpread("truth in the runner-up's view",
                       sweepLineSpread(db, lq, truth, r.runner_up_view, level_R_model, kTolerance));
}

// MAPFIX_LOCATE_DEBUG: a located sweep's posed frames, each against its truth.
void debugPosedFrames(const io::LocateOutcome& out, const Query& q) {
  std::printf("  posed frames:");
  for (std::size_t f = 0; f < q.truth.size(); ++f) {
    if (!out.result.framePosed(f)) continue;
    std::printf(" %zu %.2f m / %.2f deg;", f, positionError(out.frame_poses[f], q.truth[f]),
                rotationErrorRad(out.frame_poses[f], q.truth[f]) / kDeg);
  }
  std::printf("\n");
}

// MAPFIX_LOCATE_DEBUG: a located sweep's corner hits under its poses and under the truth.
void debugCornerHits(const LocateDb& db, const LocateQuery& lq, const io::LocateOutcome& out, const Query& q) {
  std::vector<Pose> poses;
  std::vector<char> posed;
  for (std::size_t f = 0; f < q.truth.size(); ++f) {
    poses.push_back(out.frame_poses[f]);
    posed.push_back(out.result.framePosed(f) ? 1 : 0);
  }
  std::printf("  corner hits (located / truth):");
  for (const double px : {2.0, 4.0, 8.0}) {
    const CornerHits a = cornerHits(db, out.result.view, lq.frame_lines, lq.camera, poses, posed, px);
    const CornerHits t = cornerHits(db, out.result.view, lq.frame_lines, lq.camera, q.truth, posed, px);
    std::printf(" %.0f px %d/%d / %d/%d;", px, a.hits, a.ends, t.hits, t.ends);
  }
  std::printf("\n");
}

// MAPFIX_LOCATE_DEBUG: a located sweep's rival (share, and its pose against the best's) and the error
// its control points' map corners alone imply (block_map_error.hpp) against its own.
void debugRivalAndMap(const Localizer& localizer, const LocateQuery& lq, const io::LocateOutcome& out,
                      const Query& q, const std::vector<Eigen::Vector3d>& map_vertices,
                      const std::vector<Eigen::Vector3d>& true_vertices, const std::vector<std::uint32_t>& vertex_group,
                      double map_error_m) {
  const LocateResult& r = out.result;
  const Eigen::Matrix3d& level_R_model = localizer.levelRModel();
  std::vector<char> posed;
  double error_m = 0.0, std_m = 0.0;
  for (std::size_t f = 0; f < q.truth.size(); ++f) {
    posed.push_back(r.framePosed(f) ? 1 : 0);
    if (!r.framePosed(f)) continue;
    error_m = std::max(error_m, positionError(out.frame_poses[f], q.truth[f]));
    if (!r.frame_covariances.empty()) std_m = std::max(std_m, centreStd(out.frame_poses[f], r.frame_covariances[f]));
  }
  const MapImpliedError m = mapImpliedError(localizer.sweepControlPoints(), lq.camera, lq.frames, level_R_model,
                                            q.truth, posed, map_vertices, true_vertices, vertex_group, map_error_m);
  const Eigen::Vector3d e = r.level_pose.centreModel(level_R_model) - centreOf(q.truth[0]);
  std::printf("  map alone: %s, %.2f m worst frame (centre %.2f m, horizontal %.2f m) from %zu points; located "
              "%.2f m worst frame (level centre off by %.2f, %.2f, %.2f m), reported std %.2f m\n",
              m.solved ? "solved" : "not solved", m.worst_frame_m, m.centre_m, m.horizontal_m, m.points, error_m,
              e.x(), e.y(), e.z(), std_m);
  std::printf("  map alone, one shift of %.2f m per building: std %.2f m (horizontal %.2f m) over %d buildings\n",
              map_error_m, m.building_std_m, m.building_std_horizontal_m, m.buildings);
  if (r.runner_up == 0) return;
  const Eigen::Vector3d d = r.runner_up_pose.centreModel(level_R_model) - r.level_pose.centreModel(level_R_model);
  std::printf("  rival: share %.2f (%u/%u), view %u (best %u), %.2f m (dx %.2f, dy %.2f) / %.1f deg from the best\n",
              double(r.runner_up) / std::max(1u, r.inliers), r.runner_up, r.inliers, r.runner_up_view, r.view,
              d.head<2>().norm(), d.x(), d.y(), std::abs(std::remainder(r.runner_up_pose.yaw_rad - r.level_pose.yaw_rad, kTwoPi)) / kDeg);
}

}  // namespace

int runBlock(int argc, char** argv) {
  int singles = 24, sweeps = 12;
  std::uint64_t seed = 77;      // the queries' draws
  std::uint64_t map_seed = 11;  // the map's error (io::perturbMesh)
  double map_error_m = 0.2;
  bool clutter = true;
  HashConfig hash;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--basis-separation") hash.min_basis_separation = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--basis-length") hash.min_basis_length = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--max-bases") hash.max_bases_per_view = std::uint32_t(std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--frames") singles = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--map-error") map_error_m = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--clutter") clutter = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--sweeps") sweeps = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::string(argv[i]) == "--map-seed") map_seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  io::SimScene scene;
  scene.name = "block";
  scene.up = UpAxis::kPosZ;
  const std::uint16_t wall = scene.addMaterial(170, TextureKind::kNoise, 0.3, 12),
                      pilaster = scene.addMaterial(115);
  const std::uint16_t ground = scene.addMaterial(100, TextureKind::kTiles, 1.0, 20),
                      window = scene.addMaterial(45);
  addBuildings(&scene.tracker_model, wall, pilaster);
  scene.rendered = scene.tracker_model;
  if (clutter) addClutter(&scene.rendered, ground, window);
  scene.lighting.to_light_model = Eigen::Vector3d(0.45, -0.25, 0.85);  // both sides of the street lit
  const io::SimMesh map_mesh = io::perturbMesh(scene.tracker_model, map_error_m, 0.25 * map_error_m, map_seed);
  const io::SceneData map = sceneData(map_mesh, "block");
  const std::vector<TrueEdge> true_edges = trueEdges();
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics = evalIntrinsics();
  o.hash = hash;
  o.facade = true;
  o.grid = true;
  o.grid_spacing_m = 1e9;  // no automatic grid: the street positions below
  // Pilaster sides 3-6 m apart are one facade group per direction, not one each.
  o.group_gap_m = 7.0;
  for (double x = -2; x <= 62; x += 6) {
    for (double y : {-22.0, -14.0, -6.0}) o.grid_positions.emplace_back(x, y, 7.0);
  }
  io::LocateDbData data;
  std::string error;
  if (!io::buildLocateDb(map, o, &data, &error)) {
    std::fprintf(stderr, "block: %s\n", error.c_str());
    return 1;
  }
  const std::vector<std::uint8_t> bytes = io::serializeLocateDb(data);
  io::LoadedLocateDb db;
  if (!io::bindLocateDbBytes(bytes, &db, &error)) return 1;
  std::size_t panoramas = 0;
  for (const DbView& v : db.db.views) panoramas += v.kind == std::uint32_t(ViewKind::kPanorama) ? 1 : 0;
  std::printf(
      "block: database %zu facade views + %zu panoramas, %zu lines, %zu bases, %zu entries, %zu bytes\n",
      db.db.views.size() - panoramas, panoramas, data.lines.size(), data.bases.size(), data.entries.size(),
      bytes.size());
  Renderer renderer;
  if (!renderer.init(o.intrinsics)) return 1;
  io::LocateFramesOptions options;
  // --auto-start 1: the settings a board's start runs (io::AutoStartOptions, chosen on Castle-simu:
  // 5 lines, verification within 1 m), the flags below on top of them.
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--auto-start" && std::atoi(argv[i + 1]) != 0)
      options = io::AutoStartOptions().locate;
  }
  // Repeated pilasters and windows let a wrong pose explain half a view's lines: the library's
  // default verifies against the lines of every database view within twice the view spacing of
  // a hypothesis (--verify-radius 0, only the hypothesis's view, gave one confident wrong pose of
  // 24 single frames). The map is off by 0.2 m, 0.01-0.02 view units at 10-25 m:
  // --match-tolerance / --refined-tolerance try wider consistency tolerances.
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--match-tolerance")
      options.localizer.match_tolerance = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--refined-tolerance")
      options.localizer.refined_tolerance = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--min-fraction")
      options.localizer.min_inlier_fraction = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--verify-radius") options.localizer.verify_radius_m = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--min-lines")  // agreeing lines a single frame needs (castle's flag)
      options.localizer.min_inliers = std::uint32_t(std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--time-budget") options.localizer.time_budget_ms = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--query-bases")
      options.localizer.max_query_bases = std::uint32_t(std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--vote-radius")
      options.localizer.vote_radius_bins = std::uint32_t(std::atoi(argv[i + 1]));
    (void)parseLineOption(argv[i], argv[i + 1], &options);
  }
  io::FrameLocator locator;
  if (!locator.init(db.db, o.intrinsics, options, &error)) {
    std::fprintf(stderr, "block: %s\n", error.c_str());
    return 1;
  }
  if (needsScene(options.localizer) && !locator.useScene(map.view(), &error)) {
    std::fprintf(stderr, "block: %s\n", error.c_str());
    return 1;
  }
  std::printf("block: verification radius %.1f m\n", locator.localizer().verifyRadius(ViewKind::kPerspective));
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  // Single frames looking at a facade from the street.
  Stats single;
  for (int i = 0; i < singles; ++i) {
    const bool north = i % 2 == 0;
    // A drone 14-20 m from the facade at 5-10 m, aiming at mid-height: whole pilasters in view
    // (a Vertical Line Feature needs its top and bottom corners).
    const Eigen::Vector3d eye(-2 + 64 * u(rng), north ? -20 + 6 * u(rng) : -14 + 6 * u(rng), 5 + 5 * u(rng));
    Eigen::Vector3d target(eye.x() + 12 * (u(rng) - 0.5), north ? kNorthFacadeY : kSouthFacadeY, 5.0);
    for (const Building& b : buildings()) {  // aim at the middle of the facade there
      if (b.north_side == north && target.x() >= b.x0 && target.x() <= b.x1)
        target.z() = 0.5 * b.height + u(rng) - 0.5;
    }
    Query q;
    q.truth.push_back(io::lookAt(eye, target, Eigen::Vector3d::UnitZ(), 3 * kDeg * n(rng)));
    q.ahrs.push_back(simulatedAhrs(q.truth[0], UpAxis::kPosZ, 1.0, 2 * kTwoPi * u(rng), &rng));
    q.building = buildingHit(eye, axisOf(q.truth[0]));
    if (!renderQuery(&renderer, scene, &q)) return 1;
    io::LocateOutcome out;
    if (!locator.locate({q.images[0].view()}, q.ahrs, LocateMethod::kConventional, &out, &error)) return 1;
    traceOutcome("single", i, out, &q.truth[0], level_R_model);
    // A pose located right proves the place, whichever view carried it.
    bool place = score(out, q, locator.localizer().sweepControlPoints(), &single);
    if (out.result.hypotheses > 0 && out.result.inliers > 0) {
      const Pose v = viewPose(db.db.views[out.result.view]);
      place = place || (buildingHit(centreOf(v), axisOf(v)) == q.building && q.building >= 0);
    }
    single.place_ok += place ? 1 : 0;
    if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr) {
      std::printf("single %d: looks at %s, %zu lines, view %u, inliers %u/%u runner %u, position std %.2f m: "
                  "%s\n",
                  i, q.building >= 0 ? buildings()[std::size_t(q.building)].name : "-", out.query_lines,
                  out.result.view, out.result.inliers, out.result.expected, out.result.runner_up,
                  out.result.position_std_m, out.result.reason);
      const LocateQuery& lq = locator.query();
      if (ok(out.result.status))
        std::printf("  located: tilt %.2f deg off the AHRS, rms %.2f px\n",
                    tiltOffAhrsDeg(out.result.camera_T_model, lq.frames[0].camera_R_level, level_R_model),
                    out.result.rms_px);
      if (ok(out.result.status) && out.result.matched_visibility.lines > 0)
        debugUnseenMatchedLines(map.view(), lq.camera, db.db, out.result);
      const LevelPose truth = truthLevelPose(q.truth[0], level_R_model, lq.frames[0].camera_R_level);
      int best_view = -1;
      const TruthConsistency one = bestTruthView(db.db, lq, truth, level_R_model, 0.004, &best_view);
      const TruthConsistency tight = truthConsistency(db.db, lq, truth, level_R_model, 1e9, 0.004);
      const TruthConsistency loose = truthConsistency(db.db, lq, truth, level_R_model, 1e9, 0.012);
      std::printf("  under the truth: best view %d finds %d of its %d expected (0.004); all %d views: found %d "
                  "(0.004) / %d (0.012) of %d expected, %d beyond 30 m\n",
                  best_view, one.found, one.expected,
                  tight.views, tight.found, loose.found, tight.expected, tight.far_expected);
    }
  }
  single.print("single frames, conventional");
  // Sweeps from street positions; the place is right when the retrieved panorama is within 7 m.
  Stats sweep[2];
  for (int i = 0; i < sweeps; ++i) {
    const Eigen::Vector3d eye(-2 + 64 * u(rng), -22 + 16 * u(rng), 5 + 5 * u(rng));
    Query q;
    const double yaw0 = kTwoPi * u(rng), offset = kTwoPi * u(rng);
    for (int f = 0; f < 8; ++f) {
      const double yaw = yaw0 + f * 45 * kDeg;
      const Eigen::Vector3d dir(std::cos(yaw), std::sin(yaw), std::tan((-4 + 3 * n(rng)) * kDeg));
      q.truth.push_back(io::lookAt(eye, eye + dir, Eigen::Vector3d::UnitZ(), 2 * kDeg * n(rng)));
      RollPitchYaw a = simulatedAhrs(q.truth.back(), UpAxis::kPosZ, 0.0, offset, &rng);
      a.roll_rad += kDeg * n(rng);
      a.pitch_rad += kDeg * n(rng);
      a.yaw_rad += 0.3 * kDeg * n(rng);
      q.ahrs.push_back(a);
    }
    if (!renderQuery(&renderer, scene, &q)) return 1;
    std::vector<ConstImageU8> views;
    for (const io::GreyImage& g : q.images) views.push_back(g.view());
    for (int method = 0; method < 2; ++method) {
      io::LocateOutcome out;
      if (!locator.locate(views, q.ahrs, method == 0 ? LocateMethod::kConventional : LocateMethod::kEnhanced,
                          &out, &error)) {
        return 1;
      }
      Stats& s = sweep[method];
      traceOutcome(method == 0 ? "sweep-conv" : "sweep-enh", i, out);
      const bool located_right = score(out, q, locator.localizer().sweepControlPoints(), &s);
      const LocateQuery& lq = locator.query();
      const LevelPose truth = truthLevelPose(q.truth[0], level_R_model, lq.frames[0].camera_R_level);
      // True matches available: query lines with a consistent line in a panorama within 7 m.
      std::vector<char> near(db.db.views.size(), 0);
      for (std::size_t v = 0; v < db.db.views.size(); ++v) {
        near[v] = db.db.views[v].kind == std::uint32_t(ViewKind::kPanorama) &&
                  (centreOf(viewPose(db.db.views[v])) - eye).norm() < 7.0;
      }
      for (std::size_t r = 0; r < lq.lines.size(); ++r) {
        bool any = false;
        for (std::size_t v = 0; v < db.db.views.size() && !any; ++v) {
          if (!near[v]) continue;
          for (const DbLine& l : db.db.viewLines(std::uint32_t(v)))
            any = any || trueMatch(lq.lines[r], l, truth, level_R_model);
        }
        s.true_total += any ? 1 : 0;
      }
      std::vector<std::uint32_t> found;
      for (const LineCorrespondence& c : out.result.candidates) {
        const bool is_true = near[db.db.viewOfLine(c.line)] &&
                             trueMatch(lq.lines[c.query], db.db.lines[c.line], truth, level_R_model);
        if (is_true && std::find(found.begin(), found.end(), c.query) == found.end())
          found.push_back(c.query);
        s.false_found += is_true ? 0 : 1;
      }
      s.true_found += int(found.size());
      // A sweep located right from a panorama over 7 m away still found the place.
      if (located_right || (out.result.hypotheses > 0 && out.result.inliers > 0 && near[out.result.view]))
        ++s.place_ok;
      if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr) {
        std::printf(
            "sweep %d %s: %zu lines, %zu candidates, view %u (near %d), inliers %u/%u runner %u, "
            "rms %.2f px, position std %.2f m, lofo %.2f m over %u frames: %s\n",
            i, method == 0 ? "conventional" : "enhanced", out.query_lines, out.result.candidates.size(),
            out.result.view, int(near[out.result.view]), out.result.inliers, out.result.expected,
            out.result.runner_up, out.result.rms_px, out.result.position_std_m, out.result.lofo_shift_m,
            out.result.lofo_frames, out.result.reason);
        if (out.result.hypotheses > 0 && out.result.inliers > 0)
          debugSweep(db.db, lq, out.result, truth, level_R_model);
        if (ok(out.result.status)) debugPosedFrames(out, q);
        std::vector<CornerVerdict> verdicts;
        for (const SweepControlPoint& c : locator.localizer().sweepControlPoints()) {
          verdicts.push_back(classifyCorner(c, lq.camera, q.truth[c.frame], true_edges, map_mesh.vertices,
                                            scene.tracker_model.vertices));
        }
        if (!verdicts.empty())
          printCornerClasses(ok(out.result.status) ? "(located)" : "(refused)", verdicts,
                             std::getenv("MAPFIX_LOCATE_DEBUG2") != nullptr);
        if (ok(out.result.status)) debugCornerHits(db.db, lq, out, q);
        if (ok(out.result.status))
          debugRivalAndMap(locator.localizer(), lq, out, q, map_mesh.vertices, scene.tracker_model.vertices,
                           map_mesh.vertex_group, map_error_m);
      }
    }
  }
  sweep[0].print("sweeps, conventional");
  sweep[1].print("sweeps, enhanced");
  return 0;
}

}  // namespace mapfix::locate_eval
