#include "mapfix/hal/uart.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "mapfix/hal/clock.hpp"

namespace mapfix::hal {

namespace {
struct BaudEntry {
  std::uint32_t baud;
  speed_t speed;
};
constexpr BaudEntry kBauds[] = {
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},     {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000},   {576000, B576000},   {921600, B921600},
    {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000},
};

// poll() for one event on fd, at most timeout_ms; 1 ready, 0 timeout, -EPIPE hangup, -errno.
int waitFor(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return -errno;
    if (r == 0) return 0;
    if (p.revents & events) return 1;
    if (p.revents & (POLLHUP | POLLERR)) return -EPIPE;
    if (p.revents & POLLNVAL) return -EBADF;
    return 0;
  }
}
}  // namespace

int baudToSpeed(std::uint32_t baud, std::uint32_t* speed) {
  for (const BaudEntry& e : kBauds) {
    if (e.baud == baud) {
      *speed = static_cast<std::uint32_t>(e.speed);
      return 0;
    }
  }
  return -EINVAL;
}

int makeRaw(int fd, std::uint32_t baud, bool rtscts) {
  std::uint32_t speed = 0;
  if (const int r = baudToSpeed(baud, &speed); r < 0) return r;
  termios t{};
  if (::tcgetattr(fd, &t) != 0) return -errno;
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB);
  if (rtscts) {
    t.c_cflag |= CRTSCTS;
  } else {
    t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
  }
  t.c_cc[VMIN] = 0;  // reads never block: poll() does the waiting
  t.c_cc[VTIME] = 0;
  if (::cfsetispeed(&t, static_cast<speed_t>(speed)) != 0 || ::cfsetospeed(&t, static_cast<speed_t>(speed)) != 0)
    return -errno;
  if (::tcsetattr(fd, TCSANOW, &t) != 0) return -errno;
  ::tcflush(fd, TCIOFLUSH);
  return 0;
}

Uart::~Uart() { close(); }

int Uart::open(const char* device, std::uint32_t baud, bool rtscts) {
  close();
  if (device == nullptr || device[0] == '\0') return -EINVAL;
  std::uint32_t speed = 0;
  if (const int r = baudToSpeed(baud, &speed); r < 0) return r;
  const int fd = ::open(device, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return -errno;
  if (!::isatty(fd)) {
    ::close(fd);
    return -ENOTTY;
  }
  if (const int r = makeRaw(fd, baud, rtscts); r < 0) {
    ::close(fd);
    return r;
  }
  fd_ = fd;
  return 0;
}

void Uart::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::ptrdiff_t Uart::read(std::uint8_t* buf, std::size_t n, int timeout_ms) {
  if (fd_ < 0) return -EBADF;
  const int w = waitFor(fd_, POLLIN, timeout_ms);
  if (w <= 0) return w;
  const ssize_t r = ::read(fd_, buf, n);
  if (r > 0) return r;
  if (r == 0) return -EPIPE;  // readable but nothing to read: end of file / hangup
  if (errno == EAGAIN || errno == EINTR) return 0;
  return errno == EIO ? -EPIPE : -errno;  // a pty whose other side closed reports EIO
}

std::ptrdiff_t Uart::write(const std::uint8_t* buf, std::size_t n, int timeout_ms) {
  if (fd_ < 0) return -EBADF;
  const std::int64_t deadline = monotonicNs() + std::int64_t(timeout_ms) * 1000000;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::write(fd_, buf + done, n - done);
    if (r > 0) {
      done += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno != EAGAIN && errno != EINTR) return errno == EIO ? -EPIPE : -errno;
    const std::int64_t left_ms = (deadline - monotonicNs()) / 1000000;
    if (left_ms <= 0) return -ETIMEDOUT;
    const int w = waitFor(fd_, POLLOUT, static_cast<int>(left_ms));
    if (w < 0) return w;
  }
  return static_cast<std::ptrdiff_t>(done);
}

}  // namespace mapfix::hal
