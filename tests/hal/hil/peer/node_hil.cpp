// Hardware-in-the-loop test of mapfix-node: this program plays the autopilot on a pseudo-terminal.
//   mapfix_node_hil NODE_PROGRAM [FRAMES]
// Runs `NODE --camera sim --uart PTS --frames FRAMES --gt-out FILE` (the embedded default: the
// corridor scene and flight rendered by the rasterizer, the tracker started from the flight's first
// pose), sends the autopilot's HEARTBEAT and TIMESYNC requests at 1 Hz, and checks what comes back:
// every frame passes its CRC, HEARTBEAT at 1 Hz from an onboard controller, TIMESYNC answered (ts1
// echoed), STATUSTEXT on the state changes, an ODOMETRY for (nearly) every frame that agrees with
// the simulator's truth (matched by time_usec = the gt file's t_us) within the tracker's accuracy,
// and the capture-to-receive latency (time_usec is CLOCK_MONOTONIC, the clock this program reads).
// Then a SIGTERM run with --pose-source none must send no pose (nothing invented) and shut down
// cleanly. Prints the figures; exit status 0 only when every check holds.
//
// No ATTITUDE is sent: this emulator does not know which flight time a frame was drawn at until
// the frame's pose arrives, and a wrong attitude would mislead the prediction. The attitude path is
// tested in tests/hal/hil/unit/test_node_pipeline.cpp with the true attitude.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mapfix/hal/clock.hpp"
#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "mapfix/geometry/level_frame.hpp"
#include "mapfix/geometry/so3.hpp"

using namespace mapfix;

// The tracker's accuracy on the Castle-simu run: mapfix-track on the same rendered frames (offline,
// 40 frames) has max 2.1 mm and 0.21 degrees; the node's run has real (jittered) frame times and
// the turn-arounds of the forward-and-back flight, so the bound is 5x / 2.5x that (docs/HAL.md).
constexpr double kMaxPositionErrorM = 0.010;
constexpr double kMaxRotationErrorDeg = 0.5;

namespace {
int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

struct Child {
  pid_t pid = -1;
  int out = -1;  // the node's stdout
};

Child spawn(const std::vector<std::string>& args) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) std::exit(2);
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    ::dup2(pipefd[1], 1);
    ::close(pipefd[0]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  ::close(pipefd[1]);
  c.out = pipefd[0];
  ::fcntl(c.out, F_SETFL, O_NONBLOCK);
  return c;
}

struct ReceivedPose {
  mav::Odometry odometry;
  std::int64_t received_ns = 0;
};

struct Observed {
  std::vector<ReceivedPose> poses_rx;
  std::vector<std::int64_t> heartbeat_ns;
  int heartbeat_bad_type = 0, timesync_replies = 0, timesync_bad = 0, statustext = 0, poses = 0, frames = 0;
  std::vector<std::string> texts;
  std::string stdout_text;
};

void sendTo(int fd, std::uint8_t* buf, std::size_t n) {
  if (::write(fd, buf, n) != ssize_t(n)) std::fprintf(stderr, "short write to the pty\n");
}

template <class M>
void sendMessage(int fd, const M& m, std::uint8_t seq) {
  std::uint8_t buf[mav::kMaxFrame];
  const std::size_t n = mav::encode(m, mav::Header{seq, 1, 1}, Span<std::uint8_t>(buf, sizeof(buf)));
  sendTo(fd, buf, n);
}

// Autopilot side until the node exits (or timeout_s); kill_after_s > 0 sends SIGTERM then.
int runAutopilot(int master, Child child, double timeout_s, double kill_after_s, Observed* obs, mav::Parser* parser) {
  const std::int64_t t0 = hal::monotonicNs();
  std::int64_t next_tx = t0;
  std::uint8_t seq = 0;
  std::int64_t pending_ts1 = 0;
  bool killed = false;
  int status = -1;
  for (;;) {
    const std::int64_t now = hal::monotonicNs();
    const double t = double(now - t0) / 1e9;
    if (now >= next_tx) {
      mav::Heartbeat hb;
      hb.type = 2;        // MAV_TYPE_QUADROTOR
      hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
      hb.system_status = mav::kMavStateActive;
      sendMessage(master, hb, seq++);
      mav::Timesync ts;
      ts.tc1 = 0;
      ts.ts1 = pending_ts1 = now;
      sendMessage(master, ts, seq++);
      next_tx += 1000000000;
    }
    if (kill_after_s > 0 && !killed && t > kill_after_s) {
      ::kill(child.pid, SIGTERM);
      killed = true;
    }
    pollfd p[2] = {{master, POLLIN, 0}, {child.out, POLLIN, 0}};
    ::poll(p, 2, 20);
    std::uint8_t buf[1024];
    ssize_t n;
    while ((n = ::read(master, buf, sizeof(buf))) > 0) {
      parser->push(Span<const std::uint8_t>(buf, std::size_t(n)), [&](const mav::Frame& f) {
        ++obs->frames;
        mav::Heartbeat hb;
        mav::Timesync ts;
        mav::StatusText st;
        mav::Odometry od;
        if (mav::unpack(f, &od)) {
          ++obs->poses;
          obs->poses_rx.push_back({od, hal::monotonicNs()});
        } else if (mav::unpack(f, &hb)) {
          obs->heartbeat_ns.push_back(hal::monotonicNs());
          if (hb.type != mav::kMavTypeOnboardController || hb.autopilot != mav::kMavAutopilotInvalid ||
              f.compid != mav::kCompIdVisualInertialOdometry)
            ++obs->heartbeat_bad_type;
        } else if (mav::unpack(f, &ts)) {
          ++obs->timesync_replies;
          if (ts.tc1 == 0 || ts.ts1 != pending_ts1) ++obs->timesync_bad;
        } else if (mav::unpack(f, &st)) {
          ++obs->statustext;
          obs->texts.push_back(std::string(st.text, strnlen(st.text, sizeof(st.text))));
        } else if (f.msgid == mav::VisionPositionEstimate::kId) {
          ++obs->poses;
        }
      });
    }
    char text[4096];
    while ((n = ::read(child.out, text, sizeof(text))) > 0) obs->stdout_text.append(text, std::size_t(n));
    if (::waitpid(child.pid, &status, WNOHANG) == child.pid) break;
    if (t > timeout_s) {
      ::kill(child.pid, SIGKILL);
      ::waitpid(child.pid, &status, 0);
      return -1;
    }
  }
  char text[4096];
  ssize_t n;
  while ((n = ::read(child.out, text, sizeof(text))) > 0) obs->stdout_text.append(text, std::size_t(n));
  ::close(child.out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string finalLine(const std::string& out) {
  const std::size_t p = out.rfind("final ");
  return p == std::string::npos ? "" : out.substr(p, out.find('\n', p) - p);
}

// --gt-out rows by t_us: camera_T_model of the frame captured then.
struct Truth {
  Eigen::Matrix3d camera_R_model;
  Eigen::Vector3d camera_t_model;
  long long frame = 0;  // the simulator's frame index (sequence)
};

// A counter of the final health line ("key=N"); -1 when absent.
long long finalCount(const std::string& fin, const std::string& key) {
  const std::size_t p = fin.find(" " + key + "=");
  return p == std::string::npos ? -1 : std::atoll(fin.c_str() + p + key.size() + 2);
}
std::map<std::int64_t, Truth> readTruth(const std::string& path) {
  std::map<std::int64_t, Truth> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    long long frame = 0, t_us = 0;
    Truth t;
    ss >> frame;
    t.frame = frame;
    for (int i = 0; i < 9; ++i) ss >> t.camera_R_model(i / 3, i % 3);
    ss >> t.camera_t_model.x() >> t.camera_t_model.y() >> t.camera_t_model.z() >> t_us;
    if (ss) rows[t_us] = t;
  }
  return rows;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

struct PoseCheck {
  int matched = 0, unmatched = 0, bad_fields = 0;
  double max_position_m = 0, max_rotation_deg = 0;
  std::vector<double> position_m, latency_ms;
};

// The body pose the node should send for a truth row, computed here independently of the node's
// code: NED = the model's level frame, levelRModel(up); the default mounting is the
// forward-looking camera on the FRD body with no lever arm.
PoseCheck comparePoses(const std::vector<ReceivedPose>& poses, const std::map<std::int64_t, Truth>& truth, UpAxis up) {
  PoseCheck pc;
  const Eigen::Matrix3d ned_R_model = levelRModel(up);
  for (const ReceivedPose& p : poses) {
    const mav::Odometry& od = p.odometry;
    pc.latency_ms.push_back(double(p.received_ns - std::int64_t(od.time_usec) * 1000) / 1e6);
    pc.bad_fields += od.frame_id != mav::kMavFrameLocalNed || od.child_frame_id != mav::kMavFrameBodyFrd ||
                     od.quality < 1 || od.quality > 100 || !(od.pose_covariance[0] > 0) || !(od.pose_covariance[20] > 0);
    const auto it = truth.find(std::int64_t(od.time_usec));
    if (it == truth.end()) {
      ++pc.unmatched;
      continue;
    }
    ++pc.matched;
    const Truth& t = it->second;
    const Eigen::Vector3d ned = ned_R_model * (-t.camera_R_model.transpose() * t.camera_t_model);
    const Eigen::Matrix3d ned_R_body = ned_R_model * t.camera_R_model.transpose() * cameraRFrd();
    const Eigen::Matrix3d got =
        Eigen::Quaterniond(double(od.q[0]), double(od.q[1]), double(od.q[2]), double(od.q[3])).normalized().toRotationMatrix();
    const double e_pos = (Eigen::Vector3d(double(od.x), double(od.y), double(od.z)) - ned).norm();
    const double e_rot = logSO3(got * ned_R_body.transpose()).norm() * 180.0 / M_PI;
    pc.position_m.push_back(e_pos);
    pc.max_position_m = std::max(pc.max_position_m, e_pos);
    pc.max_rotation_deg = std::max(pc.max_rotation_deg, e_rot);
  }
  return pc;
}

int openPty(char* name) {
  int master = -1, slave = -1;
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) std::exit(2);
  termios t{};
  ::tcgetattr(master, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(master, TCSANOW, &t);
  ::close(slave);  // the node opens it by name
  ::fcntl(master, F_SETFL, O_NONBLOCK);
  return master;
}

std::string tempPath(const char* stem) {
  std::string path = std::string("/tmp/") + stem + "_XXXXXX";
  const int fd = ::mkstemp(&path[0]);
  if (fd < 0) std::exit(2);
  ::close(fd);
  return path;
}

// The link checks every run makes: exit, frame counts, CRC, HEARTBEAT at 1 Hz, TIMESYNC, STATUSTEXT.
// expect_tracking: the run's flight is one the tracker tracks, so "tracker: tracking" must be among
// the state changes; otherwise (the corridor default, not tracked yet) any tracker state will do.
// The simulator camera drops the frames a real camera's queue would (docs/HAL.md) when it renders
// slower than its frame rate: a frame is captured, or counted as the camera's drop when --frames
// runs into the end of the flight (flight_frames).
void checkLink(const Observed& obs, const mav::Parser& parser, int rc, int frames, int flight_frames, double run_s,
               bool expect_tracking) {
  const std::string fin = finalLine(obs.stdout_text);
  std::printf("run: %d frames requested, %.2f s, exit %d\n%s\n", frames, run_s, rc, fin.c_str());
  check(rc == 0, "node exits 0 after --frames");
  const long long in = finalCount(fin, "frames_in"), camera_dropped = finalCount(fin, "camera_dropped");
  std::printf("frames: %lld captured, %lld dropped by the camera\n", in, camera_dropped);
  check(in == frames || (camera_dropped > 0 && in + camera_dropped == flight_frames),
        "every frame captured, or dropped by the camera and counted");
  check(finalCount(fin, "processed") == in && finalCount(fin, "dropped") == 0, "every captured frame processed");
  check(parser.stats().crc_errors == 0 && parser.stats().frames > 0,
        "every frame the node sent passed its CRC (" + std::to_string(parser.stats().frames) + " frames)");
  check(obs.heartbeat_bad_type == 0 && !obs.heartbeat_ns.empty(), "HEARTBEAT from an onboard controller, VIO component");
  double min_gap = 1e9, max_gap = 0;
  for (std::size_t i = 1; i < obs.heartbeat_ns.size(); ++i) {
    const double g = double(obs.heartbeat_ns[i] - obs.heartbeat_ns[i - 1]) / 1e9;
    min_gap = g < min_gap ? g : min_gap;
    max_gap = g > max_gap ? g : max_gap;
  }
  std::printf("heartbeats: %zu, interval %.3f..%.3f s\n", obs.heartbeat_ns.size(), min_gap, max_gap);
  check(obs.heartbeat_ns.size() >= std::size_t(run_s) - 1 && min_gap > 0.9 && max_gap < 1.1, "HEARTBEAT at 1 Hz");
  std::printf("timesync replies: %d (bad %d)\n", obs.timesync_replies, obs.timesync_bad);
  check(obs.timesync_replies >= int(run_s) - 2 && obs.timesync_bad == 0, "TIMESYNC answered, ts1 echoed, tc1 set");
  bool link_up = false, stopping = false, tracking = false, tracker_state = false;
  for (const std::string& t : obs.texts) {
    std::printf("statustext: %s\n", t.c_str());
    link_up |= t.find("link up") != std::string::npos;
    stopping |= t.find("stopping") != std::string::npos;
    tracking |= t.find("tracker: tracking") != std::string::npos;
    tracker_state |= t.find("tracker: ") != std::string::npos;
  }
  check(link_up && stopping && tracker_state && (tracking || !expect_tracking),
        expect_tracking ? "STATUSTEXT on state changes (link up, tracker: tracking, stopping)"
                        : "STATUSTEXT on state changes (link up, a tracker state, stopping)");
}

// One simulator run with --gt-out; returns the pose comparison. `extra` selects the scene.
PoseCheck simRun(const std::string& node, int frames, int flight_frames, const std::vector<std::string>& extra, UpAxis up,
                 bool expect_tracking, int* poses_received, Observed* observed = nullptr,
                 std::map<std::int64_t, Truth>* truth_out = nullptr) {
  char name[128];
  const int master = openPty(name);
  Observed obs;
  mav::Parser parser;
  const std::string gt_path = tempPath("mapfix_node_hil_gt");
  std::vector<std::string> args = {node, "--camera", "sim", "--uart", name, "--frames", std::to_string(frames),
                                   "--gt-out", gt_path};
  args.insert(args.end(), extra.begin(), extra.end());
  const std::int64_t t0 = hal::monotonicNs();
  const int rc = runAutopilot(master, spawn(args), frames / 30.0 + 40, 0, &obs, &parser);
  const double run_s = double(hal::monotonicNs() - t0) / 1e9;
  ::close(master);
  checkLink(obs, parser, rc, frames, flight_frames, run_s, expect_tracking);
  const std::map<std::int64_t, Truth> truth = readTruth(gt_path);
  ::unlink(gt_path.c_str());
  const PoseCheck pc = comparePoses(obs.poses_rx, truth, up);
  std::printf("poses: %d ODOMETRY for %d frames (%zu truth rows), matched %d, unmatched %d, bad fields %d\n",
              obs.poses, frames, truth.size(), pc.matched, pc.unmatched, pc.bad_fields);
  std::printf("pose error vs truth: position median %.4f m, max %.4f m; rotation max %.3f deg\n",
              quantile(pc.position_m, 0.5), pc.max_position_m, pc.max_rotation_deg);
  std::printf("latency capture -> received by the autopilot: p50 %.2f ms, p99 %.2f ms, max %.2f ms (%zu poses)\n",
              quantile(pc.latency_ms, 0.5), quantile(pc.latency_ms, 0.99), quantile(pc.latency_ms, 1.0),
              pc.latency_ms.size());
  check(std::int64_t(truth.size()) == finalCount(finalLine(obs.stdout_text), "processed"),
        "--gt-out: one truth row per processed frame");
  check(pc.unmatched == 0 && pc.bad_fields == 0,
        "every pose has its frame's time_usec, LOCAL_NED / BODY_FRD, quality, covariance");
  *poses_received = obs.poses;
  if (observed != nullptr) *observed = obs;
  if (truth_out != nullptr) *truth_out = truth;
  return pc;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: mapfix_node_hil NODE_PROGRAM [FRAMES]\n"), 2;
  const std::string node = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 300;
  int poses = 0;

  // 1. The embedded default: the corridor scene and flight. The tracker does not track this flight
  //    yet at the node's defaults (docs/HAL.md): the run checks the link, the truth file and the pose
  //    messages' fields, and prints the accuracy without asserting it.
  std::printf("== embedded default (corridor scene, built-in flight)\n");
  // 60 frames: rendering the corridor with its clutter is the slow part, and this run asserts no
  // accuracy. The flight is still the 300-frame one (sim.frames), so the speed is the real one.
  const int corridor_frames = std::min(frames, 60);
  (void)simRun(node, corridor_frames, 300, {}, UpAxis::kPosZ, false, &poses);
  std::printf("corridor: %d of %d frames tracked (not asserted)\n", poses, corridor_frames);

  // 2. The flight the tracker tracks: Castle-simu's model rendered along its trajectory (forward
  //    and back), the tracker started from the first pose. Poses are asserted against the truth.
  const std::string castle = std::string(MAPFIX_VISP_DATA) + "/mbt-depth/Castle-simu/Models/chateau.cao";
  if (::access(castle.c_str(), R_OK) != 0) {
    check(false, "ViSP data (scripts/deps.sh data) for the Castle-simu run: " + castle);
  } else {
    std::printf("== Castle-simu model along its trajectory (forward and back)\n");
    const std::string cfg = tempPath("mapfix_node_hil_cfg");
    std::ofstream(cfg) << "{ \"model\": { \"up\": \"+y\" }, \"sim\": { \"model\": \"" << castle
                       << "\", \"trajectory\": \"" << MAPFIX_CASTLE_GT << "\", \"frames\": " << frames << " } }\n";
    Observed obs;
    const PoseCheck pc = simRun(node, frames, frames, {"--config", cfg}, UpAxis::kPosY, true, &poses, &obs);
    ::unlink(cfg.c_str());
    check(poses >= finalCount(finalLine(obs.stdout_text), "processed") * 95 / 100,
          "an ODOMETRY for at least 95 % of the processed frames");
    char what[160];
    std::snprintf(what, sizeof(what), "poses agree with the truth (position < %.3f m, rotation < %.2f deg)",
                  kMaxPositionErrorM, kMaxRotationErrorDeg);
    check(pc.matched > 0 && pc.max_position_m < kMaxPositionErrorM && pc.max_rotation_deg < kMaxRotationErrorDeg, what);
  }

  // 3. pose.init auto: no initial pose; the localizer (database made by mapfix-db, which sits next
  //    to mapfix-node in a build) starts the tracker, frames 60-99 are grey (a covered lens), the
  //    tracker is lost and the localizer restarts it; Castle-simu as the data set has it (chateau
  //    and the placed cube). Asserted: the STATUSTEXT story, reset_counter 0 then 1 on the wire,
  //    no ODOMETRY for the covered frames, poses within the localizer's start criterion (2 cm, 2 deg).
  const std::string dir = node.substr(0, node.rfind('/') + 1), models = std::string(MAPFIX_VISP_DATA) + "/mbt-depth/Castle-simu/Models/";
  const std::string gt = MAPFIX_CASTLE_GT, place = gt.substr(0, gt.rfind('/')) + "/cube_placement.txt";
  if (::access((dir + "mapfix-db").c_str(), X_OK) != 0 || ::access(castle.c_str(), R_OK) != 0) {
    std::printf("== pose.init auto: skipped (needs %smapfix-db and ViSP data)\n", dir.c_str());
  } else {
    std::printf("== pose.init auto: the localizer starts and restarts the tracker (Castle-simu, frames 60-99 covered)\n");
    const std::string db = tempPath("mapfix_node_hil_db"), cfg = tempPath("mapfix_node_hil_cfg");
    const std::string build_db = dir + "mapfix-db --model " + models + "chateau.cao --model " + models + "cube.cao --place " +
                                 place + " --up +y --intrinsics 700,700,320,240 --size 640x480 --out " + db + " >/dev/null";
    check(std::system(build_db.c_str()) == 0, "mapfix-db builds the Castle-simu database");
    std::ofstream(cfg) << "{ \"model\": { \"up\": \"+y\" }, \"pose\": { \"init\": \"auto\", \"db\": \"" << db
                       << "\" }, \"sim\": { \"model\": [\"" << models << "chateau.cao\", \"" << models << "cube.cao\"], "
                       << "\"place\": [\"\", \"" << place << "\"], \"trajectory\": \"" << gt
                       << "\", \"frames\": 160, \"blank_frames\": [60, 99] }, "
                       // The simulator renders Castle-simu below 30 fps on a loaded machine: its camera
                       // then drops frames as a real one would; the ring does not (the capture thread
                       // waits), so what is dropped is counted by the camera only.
                       << "\"threads\": { \"drop_when_full\": false } }\n";
    Observed obs;
    std::map<std::int64_t, Truth> truth;
    const PoseCheck pc = simRun(node, 160, 160, {"--config", cfg}, UpAxis::kPosY, true, &poses, &obs, &truth);
    ::unlink(cfg.c_str());
    ::unlink(db.c_str());
    bool locating = false, relocalizing = false;
    for (const std::string& t : obs.texts) {
      locating |= t.find("tracker: locating (no pose yet)") != std::string::npos;
      relocalizing |= t.find("tracker: lost, relocalizing") != std::string::npos;
    }
    check(locating && relocalizing, "STATUSTEXT: locating (no pose yet), then lost, relocalizing");
    int resets = 0, first_reset = -1, last_reset = -1;
    for (const ReceivedPose& r : obs.poses_rx) {
      if (first_reset < 0) first_reset = r.odometry.reset_counter;
      resets += last_reset >= 0 && r.odometry.reset_counter != last_reset;
      last_reset = r.odometry.reset_counter;
    }
    std::printf("pose.init auto: %d ODOMETRY, reset_counter %d -> %d (%d changes)\n", poses, first_reset, last_reset, resets);
    check(first_reset == 0 && last_reset == 1 && resets == 1, "ODOMETRY reset_counter 0, then 1 after the restart");
    // What an integrator sees across the restart: no ODOMETRY for a covered frame, ODOMETRY again after it.
    int covered = 0, before = 0, after = 0, uncovered_frames = 0;
    for (const auto& row : truth) uncovered_frames += row.second.frame < 60 || row.second.frame > 99;
    for (const ReceivedPose& r : obs.poses_rx) {
      const auto it = truth.find(std::int64_t(r.odometry.time_usec));
      if (it == truth.end()) continue;
      covered += it->second.frame >= 60 && it->second.frame <= 99;
      before += it->second.frame < 60, after += it->second.frame > 99;
    }
    std::printf("pose.init auto: ODOMETRY %d before the covered lens, %d while covered, %d after; %d uncovered frames "
                "processed\n", before, covered, after, uncovered_frames);
    check(covered == 0 && before >= uncovered_frames / 4 && after >= uncovered_frames / 4,
          "ODOMETRY stops while the lens is covered and resumes after the restart");
    check(poses >= uncovered_frames / 2, "ODOMETRY for at least half the uncovered frames");
    check(pc.matched > 0 && pc.max_position_m < 0.02 && pc.max_rotation_deg < 2.0,
          "auto-started poses agree with the truth (position < 0.02 m, rotation < 2 deg)");
  }

  // 4. Clean shutdown on SIGTERM of an endless run, and no pose without a pose source.
  char name[128];
  const int master = openPty(name);
  Observed obs2;
  mav::Parser parser2;
  const int rc2 = runAutopilot(master, spawn({node, "--camera", "sim", "--uart", name, "--pose-source", "none"}), 15, 1.5,
                               &obs2, &parser2);
  ::close(master);
  const std::string fin2 = finalLine(obs2.stdout_text);
  check(rc2 == 0 && !fin2.empty(), "SIGTERM: clean shutdown, exit 0, final health line");
  check(obs2.poses == 0 && fin2.find("pose_source=\"no pose source\"") != std::string::npos,
        "no pose source: no ODOMETRY / VISION_POSITION_ESTIMATE invented");
  std::printf("%s\n", failures ? "HIL FAILED" : "HIL OK");
  return failures ? 1 : 0;
}
