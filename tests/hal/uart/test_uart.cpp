#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <vector>

#include "mapfix/hal/clock.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "mapfix/hal/uart.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
// A pseudo-terminal pair: the test plays the autopilot on `master`, the Uart opens `name`.
struct Pty {
  int master = -1, slave = -1;
  char name[128] = {};
  Pty() {
    REQUIRE(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
    termios t{};
    ::tcgetattr(master, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(master, TCSANOW, &t);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};

std::vector<std::uint8_t> odometryFrames(int count) {
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < count; ++i) {
    mav::Odometry od;
    od.time_usec = std::uint64_t(i);
    od.x = float(i);
    od.quality = 50;
    std::uint8_t buf[mav::kMaxFrame];
    const std::size_t n = mav::encode(od, mav::Header{std::uint8_t(i), 1, 197}, Span<std::uint8_t>(buf, sizeof(buf)));
    bytes.insert(bytes.end(), buf, buf + n);
  }
  return bytes;
}
}  // namespace

TEST_CASE("baud rates: termios constants, unsupported ones refused") {
  std::uint32_t speed = 0;
  CHECK(hal::baudToSpeed(921600, &speed) == 0);
  CHECK(speed == B921600);
  CHECK(hal::baudToSpeed(57600, &speed) == 0);
  CHECK(speed == B57600);
  CHECK(hal::baudToSpeed(12345, &speed) == -EINVAL);
}

TEST_CASE("open errors are -errno, never an exit") {
  hal::Uart u;
  CHECK(u.open("/nonexistent/ttyX", 57600) == -ENOENT);
  CHECK(u.open("", 57600) == -EINVAL);
  CHECK(u.open("/dev/null", 57600) == -ENOTTY);
  CHECK(!u.isOpen());
  Pty pty;
  CHECK(u.open(pty.name, 12345) == -EINVAL);
  std::uint8_t b[4];
  CHECK(u.read(b, sizeof(b), 0) == -EBADF);
}

// A test case of its own: qemu-user does not translate the termios speed bits (cfgetospeed reads 0
// there), so scripts/test.sh leaves only this one out of the qemu run.
TEST_CASE("the baud rate reaches the line settings") {
  Pty pty;
  hal::Uart u;
  REQUIRE(u.open(pty.name, 921600) == 0);
  termios t{};
  REQUIRE(::tcgetattr(u.fd(), &t) == 0);
  CHECK(cfgetospeed(&t) == B921600);
}

TEST_CASE("raw mode and MAVLink frames across a pseudo-terminal, both directions, partial reads") {
  Pty pty;
  hal::Uart u;
  REQUIRE(u.open(pty.name, 921600) == 0);
  termios t{};
  REQUIRE(::tcgetattr(u.fd(), &t) == 0);
  CHECK((t.c_lflag & ICANON) == 0);
  CHECK((t.c_lflag & ECHO) == 0);
  CHECK((t.c_oflag & OPOST) == 0);

  // autopilot -> node: 40 frames (includes 0x0A / 0x0D / 0x00 bytes raw mode must pass untouched)
  const auto sent = odometryFrames(40);
  REQUIRE(::write(pty.master, sent.data(), sent.size()) == ssize_t(sent.size()));
  mav::Parser parser;
  int frames = 0, reads = 0;
  std::size_t got = 0;
  const std::int64_t t0 = hal::monotonicNs();
  while (got < sent.size() && hal::monotonicNs() - t0 < 2000000000) {
    std::uint8_t buf[7];  // small on purpose: frames arrive split across reads
    const auto r = u.read(buf, sizeof(buf), 100);
    REQUIRE(r >= 0);
    got += std::size_t(r);
    ++reads;
    parser.push(Span<const std::uint8_t>(buf, std::size_t(r)), [&](const mav::Frame& f) {
      mav::Odometry od;
      if (mav::unpack(f, &od) && od.x == float(frames)) ++frames;
    });
  }
  CHECK(got == sent.size());
  CHECK(frames == 40);
  CHECK(reads > 40);
  CHECK(parser.stats().crc_errors == 0);

  // node -> autopilot
  REQUIRE(u.write(sent.data(), sent.size(), 1000) == std::ptrdiff_t(sent.size()));
  std::vector<std::uint8_t> back;
  while (back.size() < sent.size()) {
    std::uint8_t buf[512];
    const ssize_t r = ::read(pty.master, buf, sizeof(buf));
    if (r <= 0) break;
    back.insert(back.end(), buf, buf + r);
  }
  CHECK(back == sent);
}

TEST_CASE("read times out with 0, then reports the hangup of the other side") {
  Pty pty;
  hal::Uart u;
  REQUIRE(u.open(pty.name, 115200) == 0);
  std::uint8_t b[16];
  const std::int64_t t0 = hal::monotonicNs();
  CHECK(u.read(b, sizeof(b), 50) == 0);
  const std::int64_t waited_ms = (hal::monotonicNs() - t0) / 1000000;
  CHECK(waited_ms >= 45);
  CHECK(waited_ms < 1000);
  ::close(pty.master);
  pty.master = -1;
  ::close(pty.slave);  // the Uart's own fd keeps the slave open
  pty.slave = -1;
  CHECK(u.read(b, sizeof(b), 100) == -EPIPE);
}
