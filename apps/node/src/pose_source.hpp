#pragma once
// Where poses come from: the tracker (TrackerPoseSource, tracker_source.hpp) and, once it lands,
// the localizer (core/locate, issue 7). NoPoseSource runs the node without poses and says so in
// its health line; no source ever invents poses (in particular not from the simulator's truth).
#include <cstdint>

#include "frame_ring.hpp"
#include "mapfix/geometry/pose.hpp"

namespace mapfix::node {

// The autopilot's latest state, for the tracker's prediction and gravity direction.
struct AutopilotState {
  bool has_attitude = false;
  float roll = 0, pitch = 0, yaw = 0;  // rad, ATTITUDE
  float q[4] = {1, 0, 0, 0};           // ATTITUDE_QUATERNION (w x y z)
  bool quaternion_newer = false;       // the last attitude came as ATTITUDE_QUATERNION
  std::int64_t t_attitude_ns = 0;
  // The last GPS_RAW_INT with a 3D fix (fix_type >= 3); a worse fix clears has_gps.
  bool has_gps = false;
  std::int32_t lat_e7 = 0, lon_e7 = 0;  // degrees * 1e7
  std::int32_t alt_mm = 0;              // alt_ellipsoid when the autopilot sends it, else alt (MSL)
  std::uint16_t eph = 0xFFFF, epv = 0xFFFF;  // HDOP, VDOP * 100 (0xFFFF: unknown)
  std::uint32_t h_acc_mm = 0, v_acc_mm = 0;  // the receiver's accuracies (0: not sent)
  std::int64_t t_gps_ns = 0;
};

struct PoseEstimate {
  Pose camera_T_model;
  float covariance[21] = {};  // upper triangle of the 6x6 (x y z roll pitch yaw), row-major
  std::int8_t quality = 0;    // 0..100, -1 failed
  bool relocalized = false;   // a jump: the ODOMETRY reset_counter increments
};

// The localizer's share of the work (pose.init auto), for the health line.
struct PoseSourceStats {
  std::uint64_t locate_attempts = 0, located = 0, starts = 0;
  std::uint64_t locate_out_of_time = 0;  // attempts refused because the time budget ran out
  double locate_ms_max = 0.0;
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual const char* name() const = 0;
  // A short state the node reports (health, STATUSTEXT on change); a string literal.
  virtual const char* state() const { return "running"; }
  // The state is news the autopilot's operator must get now (lost, locating), not one of the
  // tracked / predicted changes the node reports at most once a second.
  virtual bool stateUrgent() const { return false; }
  virtual PoseSourceStats stats() const { return PoseSourceStats(); }
  // A one-off event for the log and STATUSTEXT (a string literal of at most 49 characters), or
  // nullptr; cleared by the call.
  virtual const char* takeNotice() { return nullptr; }
  // The next process() call runs the localizer first (the node counts the frames dropped meanwhile).
  virtual bool locating() const { return false; }
  // 1 with *out filled, 0 no pose for this frame, -errno.
  virtual int process(const FrameSlot& frame, const AutopilotState& autopilot, PoseEstimate* out) = 0;
};

class NoPoseSource final : public PoseSource {
 public:
  const char* name() const override { return "no pose source"; }
  int process(const FrameSlot&, const AutopilotState&, PoseEstimate*) override { return 0; }
};

}  // namespace mapfix::node
