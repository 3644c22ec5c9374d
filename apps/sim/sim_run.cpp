#include "sim_run.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sys/stat.h>
#include <vector>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/model_loader.hpp"
#include "mapfix/io/obj_writer.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/io/track_inputs.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/sim/post_effects.hpp"
#include "mapfix/sim/random.hpp"
#include "sim_overlay.hpp"

namespace mapfix::sim_app {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

bool writeText(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) *error = path + ": cannot write";
  return bool(f);
}

bool makeDir(const std::string& dir, std::string* error) {
  if (::mkdir(dir.c_str(), 0777) == 0 || errno == EEXIST) {
    struct stat st;
    if (::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return true;
  }
  *error = dir + ": cannot create directory (" + std::strerror(errno) + ")";
  return false;
}

std::vector<io::TrajectoryRow> loadTrajectory(const SimOptions& o, std::string* error) {
  std::vector<io::TrajectoryRow> rows;
  if (o.trajectory_csv.empty()) {
    const int frames = o.frames > 0 ? o.frames : 60;
    rows = io::builtInFlight(o.scene, frames, o.fps, o.seed);
    if (rows.empty()) {
      *error = "the built-in " + o.scene + " flight has room for " +
               std::to_string(io::builtInFlightMaxFrames(o.scene, o.fps)) + " frames at this --fps, not " +
               std::to_string(frames);
    }
    return rows;
  }
  if (!io::readTrajectoryCsv(o.trajectory_csv, &rows, error)) return {};
  if (o.frames > 0 && std::size_t(o.frames) < rows.size()) rows.resize(std::size_t(o.frames));
  return rows;
}

// AHRS: io::SimAhrs (a slowly wandering bias plus a little jitter, and a constant yaw offset).
std::string ahrsCsv(const std::vector<io::TrajectoryRow>& rows, const io::SimScene& scene, const SimOptions& o) {
  io::SimAhrs ahrs(o.seed ^ 0xA4A5ull, o.fps, o.ahrs_noise_deg, o.ahrs_yaw_offset_deg);
  std::string out = "frame,roll_deg,pitch_deg,yaw_deg\n";
  char buf[128];
  for (const io::TrajectoryRow& r : rows) {
    const RollPitchYaw m = ahrs.next(r.camera_T_model.rotation, scene.up);
    std::snprintf(buf, sizeof buf, "%lld,%.4f,%.4f,%.4f\n", static_cast<long long>(r.frame), m.roll_rad / kDeg,
                  m.pitch_rad / kDeg, m.yaw_rad / kDeg);
    out += buf;
  }
  return out;
}

// GPS: camera centre in the model's level (NED) frame, origin at the model origin. The error is a
// first-order Gauss-Markov bias (correlation 0.98 per frame) plus white noise, each half the
// variance, as receiver errors drift slowly rather than jump.
std::string gpsCsv(const std::vector<io::TrajectoryRow>& rows, const io::SimScene& scene, const SimOptions& o) {
  const double sigma_h = o.gps_sigma_m >= 0 ? o.gps_sigma_m : (scene.name == "corridor" ? 8.0 : 1.5);
  const double sigma[3] = {sigma_h, sigma_h, 1.7 * sigma_h};
  const double a = 0.98, half = std::sqrt(0.5);
  SimRandom random(o.seed ^ 0x6905ull);
  double bias[3];
  for (int k = 0; k < 3; ++k) bias[k] = sigma[k] * half * random.gaussian();
  const Eigen::Matrix3d level_R_model = levelRModel(scene.up);
  std::string out = "frame,north_m,east_m,down_m,sigma_h_m,sigma_v_m\n";
  char buf[160];
  for (const io::TrajectoryRow& r : rows) {
    const Eigen::Vector3d p = level_R_model * r.camera_T_model.originOfInverse();
    double m[3];
    for (int k = 0; k < 3; ++k) {
      bias[k] = a * bias[k] + std::sqrt(1 - a * a) * sigma[k] * half * random.gaussian();
      m[k] = p[k] + bias[k] + sigma[k] * half * random.gaussian();
    }
    std::snprintf(buf, sizeof buf, "%lld,%.3f,%.3f,%.3f,%.2f,%.2f\n", static_cast<long long>(r.frame), m[0], m[1], m[2],
                  sigma[0], sigma[2]);
    out += buf;
  }
  return out;
}

std::string cameraTxt(const SimOptions& o, const io::SimScene& scene, double map_sigma) {
  const Intrinsics& k = o.intrinsics;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "scene %s\nup %s\nsize %dx%d\nintrinsics %.6f,%.6f,%.6f,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g\n"
                "fps %.3f\nseed %llu\nnoise %.3f\nblur %.3f\nmap_sigma_m %.4f (block), %.4f (plane)\n",
                scene.name.c_str(), upAxisString(scene.up), k.width, k.height, k.fx, k.fy, k.cx, k.cy, k.distortion.k1,
                k.distortion.k2, k.distortion.p1, k.distortion.p2, k.distortion.k3, o.fps,
                static_cast<unsigned long long>(o.seed), o.noise_sigma, o.blur_sigma_px, map_sigma, map_sigma / 2);
  return buf;
}

double mapSigma(const SimOptions& o, const io::SimScene& scene) {
  return o.map_sigma_m >= 0 ? o.map_sigma_m : scene.map_sigma_m;
}

bool writeModels(const SimOptions& o, const io::SimScene& scene, const io::SimMesh& perturbed, std::string* error) {
  const double sigma = mapSigma(o, scene);
  const std::string up = std::string("up axis ") + upAxisString(scene.up) + ", metres";
  char note[160];
  std::snprintf(note, sizeof note, "perturbed: block sigma %.3f m, plane sigma %.3f m, seed %llu", sigma, sigma / 2,
                static_cast<unsigned long long>(o.seed));
  return io::writeObj(o.out_dir + "/model.obj", scene.tracker_model, "mapfix-sim " + scene.name + " tracker model\n" + up,
                      error) &&
         io::writeObj(o.out_dir + "/model_perturbed.obj", perturbed,
                      "mapfix-sim " + scene.name + " tracker model as surveyed\n" + up + "\n" + note, error) &&
         writeText(o.out_dir + "/camera.txt", cameraTxt(o, scene, sigma), error);
}

class FrameRenderer {
 public:
  bool init(const SimOptions& o, std::string* error) {
    RasterConfig config;
    config.intrinsics = o.intrinsics;
    config.supersample = o.supersample;
    memory_.assign(Rasterizer::arenaBytes(config), 0);
    arena_ = Arena(memory_.data(), memory_.size());
    frame_.width = o.intrinsics.width;
    frame_.height = o.intrinsics.height;
    frame_.pixels.assign(std::size_t(frame_.width) * std::size_t(frame_.height), 0);
    if (!ok(raster_.init(config, arena_))) {
      *error = "the camera (intrinsics and size) cannot be rendered";
      return false;
    }
    return true;
  }

  bool render(const io::SimScene& scene, const io::TrajectoryRow& row, const SimOptions& o, SimRandom* random,
              std::string* error) {
    const double gain = o.exposure * (1.0 + o.exposure_jitter * (2.0 * random->uniform01() - 1.0));
    const ImageU8 view = frame_.view();
    const Status st = raster_.render(scene.rendered.view(), scene.materialView(), row.camera_T_model, scene.lighting, view);
    if (!ok(st) || !ok(applyExposure(view, gain)) || !ok(applyBlur(view, o.blur_sigma_px)) ||
        !ok(addGaussianNoise(view, o.noise_sigma, random->nextU64()))) {
      *error = "frame " + std::to_string(row.frame) + ": rendering failed (" + statusString(st) + ")";
      return false;
    }
    return true;
  }

  const io::GreyImage& frame() const { return frame_; }

 private:
  std::vector<unsigned char> memory_;
  Arena arena_;
  Rasterizer raster_;
  io::GreyImage frame_;
};

// The --model files (each with its --place) as a scene (io::modelSimScene).
bool loadModelScene(const SimOptions& o, io::SimScene* scene, std::string* error) {
  std::vector<io::ModelFile> files;
  for (std::size_t i = 0; i < o.model_paths.size(); ++i) {
    files.push_back(io::ModelFile{o.model_paths[i], Eigen::Matrix4d::Identity()});
    Pose placement;
    if (o.model_places[i].empty()) continue;
    if (!io::loadInitPose(o.model_places[i], &placement, error)) return *error = "--place " + *error, false;
    files.back().model_T_file = placement.matrix();
  }
  return io::modelSimScene(files, parseUpAxis(o.up.c_str()).value(), scene, error);
}

}  // namespace

bool runSimulation(const SimOptions& o, std::string* error) {
  io::SimScene scene;
  if (!o.model_paths.empty()) {
    if (!loadModelScene(o, &scene, error)) return false;
  } else if (!io::buildSceneByName(o.scene, o.seed, &scene)) {
    *error = "unknown scene '" + o.scene + "' (campus, corridor)";
    return false;
  }
  const std::vector<io::TrajectoryRow> rows = loadTrajectory(o, error);
  if (rows.empty()) return false;
  const double sigma = mapSigma(o, scene);
  const io::SimMesh perturbed = io::perturbMesh(scene.tracker_model, sigma, sigma / 2, o.seed ^ 0x3A9ull);
  FrameRenderer renderer;
  if (!makeDir(o.out_dir, error) || !renderer.init(o, error) || !writeModels(o, scene, perturbed, error)) return false;
  LineOverlay overlay;
  const io::SimMesh& drawn = o.overlay_perturbed ? perturbed : scene.tracker_model;
  if (o.overlay && !overlay.init(drawn, scene.up, o.intrinsics, error)) return false;
  const bool tty = !o.quiet && ::isatty(STDERR_FILENO);
  SimRandom random(o.seed);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!renderer.render(scene, rows[i], o, &random, error)) return false;
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%04lld.%s", static_cast<long long>(rows[i].frame), o.format.c_str());
    if (!io::writeImage(o.out_dir + name, io::fromGrey(renderer.frame().view()), error)) return false;
    if (o.overlay) {
      io::Image picture;
      overlay.draw(renderer.frame(), rows[i].camera_T_model, &picture);
      std::snprintf(name, sizeof name, "/overlay_%04lld.png", static_cast<long long>(rows[i].frame));
      if (!io::writeImage(o.out_dir + name, picture, error)) return false;
    }
    if (tty) std::fprintf(stderr, "\rmapfix-sim: %s frame %zu/%zu", o.scene.c_str(), i + 1, rows.size());
  }
  if (tty) std::fprintf(stderr, "\n");
  return writeText(o.out_dir + "/gt.csv", io::formatTrajectoryCsv(rows), error) &&
         writeText(o.out_dir + "/ahrs.csv", ahrsCsv(rows, scene, o), error) &&
         writeText(o.out_dir + "/gps.csv", gpsCsv(rows, scene, o), error);
}

}  // namespace mapfix::sim_app
