#pragma once
// Serial link to the autopilot: termios raw mode 8N1, configurable baud rate, non-blocking I/O
// with poll(). Works on any tty, including a pseudo-terminal (tests, HIL). Every call returns
// >= 0 on success or -errno; nothing here exits, throws or retries on its own: the caller decides
// (the node reopens with back-off).
#include <cstddef>
#include <cstdint>

namespace mapfix::hal {

class Uart {
 public:
  Uart() = default;
  ~Uart();
  Uart(const Uart&) = delete;
  Uart& operator=(const Uart&) = delete;

  // Opens `device` (O_NOCTTY | O_NONBLOCK) and puts it in raw mode at `baud`; 0 or -errno
  // (-EINVAL for a baud rate termios does not have, -ENOTTY for a file that is not a terminal).
  int open(const char* device, std::uint32_t baud, bool rtscts = false);
  void close();
  bool isOpen() const { return fd_ >= 0; }
  int fd() const { return fd_; }

  // Waits at most timeout_ms for data, then reads what is there (at most n bytes). Returns the
  // count, 0 on timeout, -EPIPE when the other end hung up, or another -errno.
  std::ptrdiff_t read(std::uint8_t* buf, std::size_t n, int timeout_ms);
  // Writes all n bytes, waiting for room at most timeout_ms in total. Returns n, or -ETIMEDOUT
  // (some bytes may have gone out), -EPIPE, or another -errno.
  std::ptrdiff_t write(const std::uint8_t* buf, std::size_t n, int timeout_ms);

 private:
  int fd_ = -1;
};

// The termios speed constant of a baud rate, or -EINVAL (exposed for tests and config checks).
int baudToSpeed(std::uint32_t baud, std::uint32_t* speed);
// Puts an open terminal file descriptor in raw 8N1 mode at `baud`; 0 or -errno.
int makeRaw(int fd, std::uint32_t baud, bool rtscts);

}  // namespace mapfix::hal
