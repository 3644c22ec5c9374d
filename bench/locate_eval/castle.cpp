// Castle-simu with no prior pose: every frame alone, conventional hashing against facade views of
// chateau.cao + cube.cao, gravity from a simulated AHRS (truth + noise), scored against gt.csv.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "castle_funnel.hpp"
#include "eval.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/obj_writer.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "matched_lines.hpp"
#include "nees.hpp"

namespace mapfix::locate_eval {

namespace {

const std::string kCastle = std::string(MAPFIX_VISP_DATA) + "/mbt-depth/Castle-simu";

// The castle and the cube each a survey block of the map, each face its outline: the mesh
// perturbMesh moves as real maps are off (--map-error).
bool castleSurveyMesh(const std::vector<io::ModelFile>& files, io::SimMesh* mesh, std::string* error) {
  for (const io::ModelFile& file : files) {
    io::ModelLoadOptions load;
    load.scene.up = upVector(UpAxis::kPosY);
    io::SceneData part;
    io::LoadError le;
    if (!io::loadModel({file}, load, &part, &le)) return *error = le.toString(), false;
    mesh->beginGroup(file.path);
    // One vertex per position, welded as the line model welds them (io::weldVertices): a point the
    // file lists twice would otherwise be moved twice, apart, and split its edges.
    const std::vector<std::uint32_t> canonical = io::weldVertices(part.vertices);
    std::vector<std::uint32_t> index(part.vertices.size());
    for (std::size_t i = 0; i < part.vertices.size(); ++i)
      index[i] = canonical[i] == i ? mesh->addVertex(part.vertices[i]) : index[canonical[i]];
    for (const Face& f : part.faces) {
      if (f.loop_count != 1)
        return *error = file.path + ": a face with holes (--map-error takes none)", false;
      const FaceLoop& l = part.loops[f.first_loop];
      std::vector<std::uint32_t> loop;
      for (std::uint32_t i = 0; i < l.count; ++i) loop.push_back(index[part.loop_indices[l.first + i]]);
      (void)mesh->addPolygon(loop, 0);
    }
  }
  return true;
}

// The largest distance any vertex moved: what --map-error's map is off by at worst.
double largestVertexMove(const io::SimMesh& a, const io::SimMesh& b) {
  double largest = 0;
  for (std::size_t i = 0; i < a.vertices.size(); ++i)
    largest = std::max(largest, (a.vertices[i] - b.vertices[i]).norm());
  return largest;
}

// The database and the model it was built from (the edge check's scene): the files as loaded, or
// with map_error_m > 0 the survey mesh perturbed as the block's map is (0.25 of it per plane).
bool castleDb(double map_error_m, std::uint64_t map_seed, const std::string& map_out, bool bins_on_axes,
              io::LoadedLocateDb* db, io::SceneData* scene, std::string* error) {
  io::ModelFile chateau{kCastle + "/Models/chateau.cao"};
  io::ModelFile cube{kCastle + "/Models/cube.cao"};
  Pose placement;
  if (!io::loadInitPose(std::string(MAPFIX_TEST_DATA) + "/castle_simu/cube_placement.txt", &placement, error))
    return false;
  cube.model_T_file = placement.matrix();
  if (map_error_m > 0) {
    io::SimMesh exact;
    if (!castleSurveyMesh({chateau, cube}, &exact, error)) return false;
    // perturbMesh snaps every vertex onto its planes' meeting point, which moves the castle's
    // vertices by up to 0.7 mm at no error at all (its faces are not exactly planar): only the
    // difference the error makes is applied to the exact vertices.
    io::SimMesh map = io::perturbMesh(exact, map_error_m, 0.25 * map_error_m, map_seed);
    const io::SimMesh snapped = io::perturbMesh(exact, 0.0, 0.0, map_seed);
    for (std::size_t i = 0; i < map.vertices.size(); ++i)
      map.vertices[i] = exact.vertices[i] + (map.vertices[i] - snapped.vertices[i]);
    std::printf("castle-simu: map error %.4f m (seed %llu), largest vertex move %.4f m\n", map_error_m,
                (unsigned long long)map_seed, largestVertexMove(exact, map));
    *scene = sceneData(map, "castle", upVector(UpAxis::kPosY));
    char comment[96];
    std::snprintf(comment, sizeof comment, "Castle-simu map off by %g m (seed %llu), up +y", map_error_m,
                  (unsigned long long)map_seed);
    if (!map_out.empty() && !io::writeObj(map_out, map, comment, error)) return false;
  } else {
    if (!map_out.empty()) return *error = "--map-out: only with --map-error", false;
    io::ModelLoadOptions load;
    load.scene.up = upVector(UpAxis::kPosY);
    io::LoadError le;
    if (!io::loadModel({chateau, cube}, load, scene, &le)) return *error = le.toString(), false;
  }
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosY;
  o.facade_bins_on_axes = bins_on_axes;
  (void)io::parseIntrinsics("700,700,320,240", &o.intrinsics, error);
  o.intrinsics.width = 640;
  o.intrinsics.height = 480;
  io::LocateDbData data;
  if (!io::buildLocateDb(*scene, o, &data, error)) return false;
  std::printf("database: %zu views, %zu lines, %zu bases, %zu entries, %zu bytes\n", data.views.size(),
              data.lines.size(), data.bases.size(), data.entries.size(), io::serializeLocateDb(data).size());
  return io::bindLocateDbBytes(io::serializeLocateDb(data), db, error);
}

void printFunnel(const CastleFrameFunnel& f, int (&losses)[6]) {
  ++losses[int(f.loss)];
  std::printf(
      "  funnel %-18s true lines %2u, truth support %2u (view %2u), true candidates %3u in %u views, nearest "
      "verified %.3f m %.1f deg, best %.3f m %.1f deg, rival %.3f m %.1f deg\n",
      castleLossName(f.loss), f.true_lines, f.support, f.support_view, f.true_candidates, f.candidate_views,
      f.nearest_m, f.nearest_deg, f.best_m, f.best_deg, f.rival_m, f.rival_deg);
}

void printFunnelSummary(const int (&losses)[6]) {
  std::printf("castle-simu funnel:");
  for (int i = 0; i < 6; ++i) std::printf(" %s %d", castleLossName(CastleLoss(i)), losses[i]);
  std::printf("\n");
}

}  // namespace

int runCastle(int argc, char** argv) {
  std::string db_path, ahrs_out;
  double noise_deg = 1.0;
  double yaw_offset_rad = 0.7;  // the AHRS yaw's offset (--yaw-offset-deg): unknown, or a compass's error
  // --ahrs-seed: the simulated AHRS noise's draws. 7 is the set every Castle figure was tuned on; any
  // other seed is a Castle set no rule has seen (the images and truth stay the same).
  unsigned long long ahrs_seed = 7;
  bool funnel = false;  // --funnel 1: where each frame is lost, against the truth (castle_funnel.hpp)
  bool nees_frames = false;  // --nees 1: each located frame's NEES and reported standard deviations
  double map_error_m = 0;    // --map-error: 0, the model files as they are (the images' own model)
  std::uint64_t map_seed = 1;
  std::string map_out;
  bool bins_on_axes = false;
  io::LocateFramesOptions options;
  // Castle-simu's facade views hold 5-8 lines each: verify against the views within 1 m of a
  // hypothesis, and ask for 5 agreeing lines (4 let two wrong poses through).
  options.localizer.verify_radius_m = 1.0;
  options.localizer.min_inliers = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--db")
      db_path = v;
    else if (k == "--ahrs-out")
      ahrs_out = v;
    else if (k == "--noise-deg")
      noise_deg = std::atof(v.c_str());
    else if (k == "--verify-radius")
      options.localizer.verify_radius_m = std::atof(v.c_str());
    else if (k == "--min-lines")
      options.localizer.min_inliers = std::uint32_t(std::atoi(v.c_str()));
    else if (k == "--min-fraction")  // of the view's expected lines found (min_inlier_fraction)
      options.localizer.min_inlier_fraction = std::atof(v.c_str());
    else if (k == "--yaw-offset-deg")
      yaw_offset_rad = std::atof(v.c_str()) * 3.14159265358979 / 180.0;
    else if (k == "--ahrs-seed")
      ahrs_seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--funnel")
      funnel = std::atoi(v.c_str()) != 0;
    else if (k == "--nees")
      nees_frames = std::atoi(v.c_str()) != 0;
    else if (k == "--map-error")  // metres: the database's and the checks' map off as perturbMesh moves it
      map_error_m = std::atof(v.c_str());
    else if (k == "--map-out")  // the perturbed map as OBJ (castle frame, already placed), for the programs
      map_out = v;
    else if (k == "--facade-bins")  // on-axes: LocateDbBuildOptions::facade_bins_on_axes
      bins_on_axes = v == "on-axes";
    else if (k == "--map-seed")
      map_seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--time-budget")
      options.localizer.time_budget_ms = std::atof(v.c_str());
    else
      (void)parseLineOption(k, v, &options);
  }
  std::string error;
  io::LoadedLocateDb db;
  io::SceneData scene;
  // The model is loaded either way: the edge check needs it with a database file too.
  const bool loaded = castleDb(map_error_m, map_seed, map_out, bins_on_axes, &db, &scene, &error) &&
                      (db_path.empty() || io::loadLocateDb(db_path, &db, &error));
  std::vector<io::TrajectoryRow> truth;
  if (!loaded ||
      !io::readTrajectoryCsv(std::string(MAPFIX_TEST_DATA) + "/castle_simu/gt.csv", &truth, &error)) {
    std::fprintf(stderr, "mapfix-locate-eval: %s\n", error.c_str());
    return 1;
  }
  Intrinsics k;
  (void)io::parseIntrinsics("700,700,320,240", &k, &error);
  k.width = 640;
  k.height = 480;
  io::FrameLocator locator;
  if (!locator.init(db.db, k, options, &error)) {
    std::fprintf(stderr, "mapfix-locate-eval: %s\n", error.c_str());
    return 1;
  }
  if (needsScene(options.localizer) && !locator.useScene(scene.view(), &error)) {
    std::fprintf(stderr, "mapfix-locate-eval: %s\n", error.c_str());
    return 1;
  }
  std::printf("castle-simu: verification radius %.2f m\n", locator.localizer().verifyRadius(ViewKind::kPerspective));
  std::mt19937_64 rng(ahrs_seed);
  std::FILE* ahrs_file = ahrs_out.empty() ? nullptr : std::fopen(ahrs_out.c_str(), "w");
  if (ahrs_file != nullptr) std::fprintf(ahrs_file, "frame,roll_deg,pitch_deg,yaw_deg\n");
  int located = 0, good = 0, wrong = 0;
  std::vector<double> ms, pos_err, rot_err;
  NeesStats nees, right_nees, wrong_nees;  // all located; within 2 cm / 2 deg; the others
  int losses[6] = {};
  for (const io::TrajectoryRow& row : truth) {
    char path[512];
    std::snprintf(path, sizeof path, "%s/Images/Image_%04d.pgm", kCastle.c_str(), int(row.frame));
    io::GreyImage image;
    if (!io::readGrey(path, &image, &error)) {
      std::fprintf(stderr, "mapfix-locate-eval: %s\n", error.c_str());
      return 1;
    }
    const RollPitchYaw ahrs = simulatedAhrs(row.camera_T_model, UpAxis::kPosY, noise_deg, yaw_offset_rad, &rng);
    if (ahrs_file != nullptr) {
      const double d = 180.0 / 3.14159265358979;
      std::fprintf(ahrs_file, "%d,%.6f,%.6f,%.6f\n", int(row.frame), ahrs.roll_rad * d, ahrs.pitch_rad * d,
                   ahrs.yaw_rad * d);
    }
    io::LocateOutcome out;
    if (!locator.locate({image.view()}, {ahrs}, LocateMethod::kConventional, &out, &error)) {
      std::fprintf(stderr, "mapfix-locate-eval: %s\n", error.c_str());
      return 1;
    }
    traceOutcome("castle", int(row.frame), out, &row.camera_T_model, locator.localizer().levelRModel());
    ms.push_back(out.locate_ms);
    const bool is_located = ok(out.result.status);
    double e_pos = 0, e_rot = 0;
    if (is_located) {
      ++located;
      e_pos = positionError(out.frame_poses[0], row.camera_T_model);
      e_rot = rotationErrorRad(out.frame_poses[0], row.camera_T_model) * 180.0 / 3.14159265358979;
      const bool within = e_pos <= 0.02 && e_rot <= 2.0;
      (within ? good : wrong) += 1;
      pos_err.push_back(e_pos);
      rot_err.push_back(e_rot);
      nees.add(out, {row.camera_T_model});
      (within ? right_nees : wrong_nees).add(out, {row.camera_T_model});
    }
    std::printf(
        "frame %2d %-8s lines %3zu view %3u inliers %2u/%2u runner %2u hyp %4u  err %.4f m %.3f deg  %.2f ms "
        " %s\n",
        int(row.frame), is_located ? "located" : "rejected", out.query_lines, out.result.view,
        out.result.inliers, out.result.expected, out.result.runner_up, out.result.hypotheses, e_pos, e_rot,
        out.locate_ms, out.result.reason);
    if (is_located && nees_frames) std::printf("  %s; rms %.3f px\n", nees.last().c_str(), out.result.rms_px);
    if (is_located && std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr &&
        out.result.matched_visibility.lines > 0)
      debugUnseenMatchedLines(scene.view(), locator.query().camera, db.db, out.result);
    if (is_located && std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr &&
        std::string(std::getenv("MAPFIX_LOCATE_DEBUG")) == "2")
      debugControlPoints(locator.query().camera, db.db, locator.query(), locator.localizer().levelRModel(),
                         out.result, row.camera_T_model);
    if (funnel) printFunnel(castleFunnel(locator, db.db, out, row.camera_T_model, e_pos <= 0.02 && e_rot <= 2.0), losses);
  }
  if (funnel) printFunnelSummary(losses);
  if (ahrs_file != nullptr) std::fclose(ahrs_file);
  std::sort(ms.begin(), ms.end());
  std::sort(pos_err.begin(), pos_err.end());
  std::printf(
      "castle-simu: %zu frames, located %d (within 2 cm / 2 deg: %d, wrong: %d), median locate %.2f ms, max "
      "%.2f ms, "
      "median position error %.4f m\n",
      truth.size(), located, good, wrong, ms[ms.size() / 2], ms.back(),
      pos_err.empty() ? 0.0 : pos_err[pos_err.size() / 2]);
  std::printf("castle-simu: %s\n", nees.summary().c_str());
  std::printf("castle-simu right: %s\n", right_nees.summary().c_str());
  std::printf("castle-simu wrong: %s\n", wrong_nees.summary().c_str());
  return 0;
}

}  // namespace mapfix::locate_eval
