#include "link.hpp"

#include <poll.h>
#include <unistd.h>

namespace mapfix::node {

static int waitWake(int timeout_ms, int wake_fd, int link_fd) {
  pollfd p[2] = {{wake_fd, POLLIN, 0}, {link_fd, POLLIN, 0}};
  const int r = ::poll(p, 2, timeout_ms);
  if (r > 0 && (p[0].revents & POLLIN)) {
    std::uint64_t n = 0;
    (void)!::read(wake_fd, &n, sizeof(n));
  }
  return r;
}

int Link::service(int timeout_ms, int wake_fd, std::int64_t now_ns, AutopilotState* autopilot) {
  if (!uart_.isOpen()) {
    if (wake_fd >= 0) waitWake(timeout_ms, wake_fd, -1);
    return -19;  // ENODEV
  }
  // A frame ready (wake_fd) ends the wait early; the link is then read without waiting.
  if (wake_fd >= 0 && timeout_ms > 0) {
    waitWake(timeout_ms, wake_fd, uart_.fd());
    timeout_ms = 0;
  }
  const std::ptrdiff_t n = uart_.read(rx_, sizeof(rx_), timeout_ms);
  if (n < 0) return int(n);
  parser_.push(Span<const std::uint8_t>(rx_, std::size_t(n)), [&](const mav::Frame& f) { handle(f, now_ns, autopilot); });
  return 0;
}

void Link::handle(const mav::Frame& f, std::int64_t now_ns, AutopilotState* autopilot) {
  ++stats_.rx_frames;
  mav::Heartbeat hb;
  mav::Timesync ts;
  mav::Attitude att;
  mav::AttitudeQuaternion aq;
  mav::GpsRawInt gps;
  if (mav::unpack(f, &hb)) {
    // Only an autopilot's heartbeat counts for the link state (not a GCS or another companion).
    if (hb.autopilot != mav::kMavAutopilotInvalid) {
      last_heartbeat_ns_ = now_ns;
      ++stats_.heartbeats_rx;
    }
  } else if (mav::unpack(f, &ts)) {
    if (ts.tc1 == 0) {  // a request: answer with our clock, echo theirs
      mav::Timesync reply;
      reply.tc1 = now_ns;
      reply.ts1 = ts.ts1;
      reply.target_system = f.sysid;
      reply.target_component = f.compid;
      if (send(reply) == 0) ++stats_.timesync_replies;
    }
  } else if (mav::unpack(f, &att)) {
    autopilot->has_attitude = true;
    autopilot->roll = att.roll, autopilot->pitch = att.pitch, autopilot->yaw = att.yaw;
    autopilot->quaternion_newer = false;
    autopilot->t_attitude_ns = now_ns;
  } else if (mav::unpack(f, &aq)) {
    autopilot->has_attitude = true;
    for (int i = 0; i < 4; ++i) autopilot->q[i] = aq.q[i];
    autopilot->quaternion_newer = true;
    autopilot->t_attitude_ns = now_ns;
  } else if (mav::unpack(f, &gps)) {
    storeGps(gps, now_ns, autopilot);
  }
}

// Only a 3D fix (GPS_FIX_TYPE_3D_FIX and better: DGPS, RTK) is a position the tracker can use.
void Link::storeGps(const mav::GpsRawInt& gps, std::int64_t now_ns, AutopilotState* autopilot) {
  autopilot->has_gps = gps.fix_type >= 3;
  if (!autopilot->has_gps) return;
  autopilot->lat_e7 = gps.lat, autopilot->lon_e7 = gps.lon;
  autopilot->alt_mm = gps.alt_ellipsoid != 0 ? gps.alt_ellipsoid : gps.alt;
  autopilot->eph = gps.eph, autopilot->epv = gps.epv;
  autopilot->h_acc_mm = gps.h_acc, autopilot->v_acc_mm = gps.v_acc;
  autopilot->t_gps_ns = now_ns;
}

int Link::sendHeartbeat(std::uint8_t system_status) {
  mav::Heartbeat hb;
  hb.type = mav::kMavTypeOnboardController;
  hb.autopilot = mav::kMavAutopilotInvalid;
  hb.system_status = system_status;
  return send(hb);
}

int Link::sendStatusText(std::uint8_t severity, const char* text) {
  mav::StatusText st;
  st.severity = severity;
  st.setText(text);
  return send(st);
}

}  // namespace mapfix::node
