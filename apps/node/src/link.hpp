#pragma once
// The autopilot link: a UART (or pseudo-terminal) carrying MAVLink 2. Sends HEARTBEAT (onboard
// controller), STATUSTEXT, poses; answers TIMESYNC requests (tc1 = our clock in ns, ts1 echoed);
// reads the autopilot's HEARTBEAT (link state), attitude and GPS_RAW_INT. Encodes into a member buffer: no
// allocation per message.
#include <cstdint>
#include <string>

#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "mapfix/hal/uart.hpp"
#include "pose_source.hpp"

namespace mapfix::node {

struct LinkStats {
  std::uint64_t tx_frames = 0, tx_errors = 0, rx_frames = 0, heartbeats_rx = 0, timesync_replies = 0;
};

class Link {
 public:
  Link(std::uint8_t sysid, std::uint8_t compid) : header_{0, sysid, compid} {}
  int open(const std::string& device, std::uint32_t baud) { return uart_.open(device.c_str(), baud); }
  void close() { uart_.close(); }
  bool isOpen() const { return uart_.isOpen(); }
  // Waits at most timeout_ms for link data or for `wake_fd` (an eventfd, -1 = none) to become
  // readable, then handles what arrived; 0 or -errno (-EPIPE: hung up).
  int service(int timeout_ms, int wake_fd, std::int64_t now_ns, AutopilotState* autopilot);
  // The autopilot's HEARTBEAT seen within the last 3 s.
  bool autopilotAlive(std::int64_t now_ns) const { return last_heartbeat_ns_ != 0 && now_ns - last_heartbeat_ns_ < 3000000000LL; }
  int sendHeartbeat(std::uint8_t system_status);
  int sendStatusText(std::uint8_t severity, const char* text);
  template <class M>
  int send(const M& m) {
    const std::size_t n = mav::encode(m, header_, Span<std::uint8_t>(tx_, sizeof(tx_)));
    ++header_.seq;
    if (!uart_.isOpen()) return -19;  // -ENODEV: no link (yet); not a transmit error
    const std::ptrdiff_t w = uart_.write(tx_, n, 20);
    if (w < 0) ++stats_.tx_errors;
    else ++stats_.tx_frames;
    return w < 0 ? int(w) : 0;
  }
  const LinkStats& stats() const { return stats_; }
  const mav::ParserStats& parserStats() const { return parser_.stats(); }

 private:
  void handle(const mav::Frame& f, std::int64_t now_ns, AutopilotState* autopilot);
  static void storeGps(const mav::GpsRawInt& gps, std::int64_t now_ns, AutopilotState* autopilot);
  hal::Uart uart_;
  mav::Parser parser_;
  mav::Header header_;
  std::uint8_t tx_[mav::kMaxFrame] = {};
  std::uint8_t rx_[512] = {};
  std::int64_t last_heartbeat_ns_ = 0;
  LinkStats stats_;
};

}  // namespace mapfix::node
