#pragma once
// Shared by the evaluation's parts.
#include <random>
#include <string>

#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/locate_scene.hpp"
#include "mapfix/io/scene_data.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/level_pose.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix::locate_eval {

// The AHRS a drone would report for a true pose: roll and pitch with noise_deg (normal), yaw with
// a constant offset (unknown to the localizer) plus the same noise.
RollPitchYaw simulatedAhrs(const Pose& camera_T_model, UpAxis up, double noise_deg, double yaw_offset_rad,
                           std::mt19937_64* rng);

// The generated scenes' camera: f = 400 px, 640 x 480, principal point at the centre.
Intrinsics evalIntrinsics();

// The localizer's model of a generated scene (z up unless told): every polygon of `mesh`, one
// block `name`.
io::SceneData sceneData(const io::SimMesh& mesh, const char* name,
                        const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());
// The true level pose of a query frame: yaw from the true rotation, t from the true camera centre.
LevelPose truthLevelPose(const Pose& truth, const Eigen::Matrix3d& level_R_model,
                         const Eigen::Matrix3d& camera_R_level);
// A panorama query line's true match: the database line under the true level pose lands on it
// (same class, midpoint azimuths within 0.03 rad, heights overlapping by half the shorter).
bool trueMatch(const QueryLine& q, const DbLine& l, const LevelPose& truth,
               const Eigen::Matrix3d& level_R_model);

// The query-line options the evaluations share: --lines corners|segments|both, --classify 0|1,
// --border-px PX, --max-lean L, --plumb 0|1, --plumb-step N, --plumb-min-px PX, --canny-low N, --canny-high
// N, --min-line-px PX; and the enhanced method's --similarity ncc|coverage, --min-coverage C,
// --neighbour-credit C, --min-ncc C,
// --runner-up R (NCC), --coverage-runner-up R, --above-chance 0|1, --views-to-verify N, --guided-matches 0|1;
// sweeps: --sweep-resection all|one, --sweep-tilt-deg D,
// --sweep-yaw-deg D, --sweep-frame-tilt 0|1, --sweep-frame-yaw 0|1, --sweep-lines 0|1, --sweep-vp 0|1,
// --sweep-vp-min-px PX, --sweep-vp-gate-deg D, --sweep-max-rotation-std-deg D,
// --unfixed-frames refuse|unposed, --verify-frame-yaw 0|1, --verify-frame-yaw-sigmas K,
// --verify-frame-yaw-lines N, --sweep-tolerance-scale K, --sweep-unique-corners 0|1,
// --expect-in-frames 0|1; the map's accuracy --map-accuracy M, --map-accuracy-scale K; the map's
// error in the reported covariance --covariance-map-sigma M; the AHRS yaw as a compass
// --heading-window-deg D; the edge check --edge-check 0|1 (kEdgeCheckRatio), --edge-check-ratio R
// (1e9: never decides, only reports the supports), --edge-check-min-share S; the located pose's
// outline share --edge-share 0|1 (report only: the trace's "pose edge share"); the located pose's matched
// lines seen from it --visible-share 0|1 (report only: the trace's "matched visible"), --min-visible S
// (LocalizerConfig::min_matched_visible_share), --visible-front-face 0|1 (the recheck's hidden-line
// front-face rule). False: not one of them.
// --edge-check 1: LocalizerConfig::edge_check_ratio (docs/LOCALIZATION.md section 7, session 11).
constexpr double kEdgeCheckRatio = 1.5;
// Whether the evals attach the model (useScene): the programs' own rule.
using io::needsScene;
bool parseLineOption(const std::string& key, const std::string& value, io::LocateFramesOptions* options);

// With MAPFIX_LOCATE_TRACE set: the query's decisions and pose, bit for bit, on stderr (trace.cpp);
// with the query's truth (its first frame's camera_T_model) also how far the best and the rival
// hypotheses' centres are from the true one.
void traceOutcome(const char* label, int index, const io::LocateOutcome& out, const Pose* truth = nullptr,
                  const Eigen::Matrix3d& level_R_model = Eigen::Matrix3d::Identity());

int runCastle(int argc, char** argv);
int runRooms(int argc, char** argv);
int runBlock(int argc, char** argv);

}  // namespace mapfix::locate_eval
