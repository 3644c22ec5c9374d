// Hardware-in-the-loop test of mapfix-node: this program plays the autopilot on a pseudo-terminal.
//   mapfix_node_hil NODE_PROGRAM [FRAMES]
// Runs `NODE --camera sim --uart PTS --frames FRAMES`, sends the autopilot's HEARTBEAT and TIMESYNC
// requests at 1 Hz, and checks what comes back: every frame passes its CRC, HEARTBEAT at 1 Hz from
// an onboard controller, TIMESYNC answered (ts1 echoed), STATUSTEXT on the state changes, and no
// pose messages while the node has no pose source (it must not invent poses). Then a SIGTERM run
// must shut down cleanly. Prints the figures; exit status 0 only when every check holds.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mapfix/hal/clock.hpp"
#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"

using namespace mapfix;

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

struct Observed {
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
      mav::Attitude att;
      att.roll = 0.01f;
      sendMessage(master, att, seq++);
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
        if (mav::unpack(f, &hb)) {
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
        } else if (f.msgid == mav::Odometry::kId || f.msgid == mav::VisionPositionEstimate::kId) {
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
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: mapfix_node_hil NODE_PROGRAM [FRAMES]\n"), 2;
  const std::string node = argv[1];
  const int frames = argc > 2 ? std::atoi(argv[2]) : 300;
  char name[128];
  int master = openPty(name);
  Observed obs;
  mav::Parser parser;
  const std::int64_t t0 = hal::monotonicNs();
  const int rc = runAutopilot(master, spawn({node, "--camera", "sim", "--uart", name, "--frames", std::to_string(frames)}),
                              frames / 30.0 + 20, 0, &obs, &parser);
  const double run_s = double(hal::monotonicNs() - t0) / 1e9;
  ::close(master);
  const std::string fin = finalLine(obs.stdout_text);
  std::printf("run: %d frames requested, %.2f s, exit %d\n%s\n", frames, run_s, rc, fin.c_str());
  check(rc == 0, "node exits 0 after --frames");
  check(fin.find("frames_in=" + std::to_string(frames) + " ") != std::string::npos, "all frames captured");
  check(fin.find("processed=" + std::to_string(frames) + " ") != std::string::npos, "all frames processed");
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
  bool link_up = false, stopping = false;
  for (const std::string& t : obs.texts) {
    std::printf("statustext: %s\n", t.c_str());
    link_up |= t.find("link up") != std::string::npos;
    stopping |= t.find("stopping") != std::string::npos;
  }
  check(link_up && stopping, "STATUSTEXT on state changes (link up, stopping)");
  check(obs.poses == 0 && fin.find("pose_source=\"no pose source\"") != std::string::npos,
        "no pose source: no ODOMETRY / VISION_POSITION_ESTIMATE invented");

  // Clean shutdown on SIGTERM of an endless run.
  master = openPty(name);
  Observed obs2;
  mav::Parser parser2;
  const int rc2 = runAutopilot(master, spawn({node, "--camera", "sim", "--uart", name}), 15, 1.5, &obs2, &parser2);
  ::close(master);
  check(rc2 == 0 && !finalLine(obs2.stdout_text).empty(), "SIGTERM: clean shutdown, exit 0, final health line");
  std::printf("%s\n", failures ? "HIL FAILED" : "HIL OK");
  return failures ? 1 : 0;
}
