#pragma once
// The MAVLink common.xml messages mapfix decodes and encodes. Each struct lists its fields once,
// in wire order (MAVLink 1 fields sorted by type size, largest first; extension fields after them
// in XML order), through fields(); the same list packs and unpacks, so the two cannot disagree.
// Ids, CRC_EXTRA and lengths: docs/MAVLINK.md (cross-checked against node-mavlink).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "mapfix/hal/mavlink.hpp"

namespace mapfix::mav {

// Enumeration values used here (common.xml / minimal.xml).
constexpr std::uint8_t kMavTypeOnboardController = 18;
constexpr std::uint8_t kMavAutopilotInvalid = 8;
constexpr std::uint8_t kMavStateStandby = 3;
constexpr std::uint8_t kMavStateActive = 4;
constexpr std::uint8_t kMavStateCritical = 5;
constexpr std::uint8_t kCompIdOnboardComputer = 191;
constexpr std::uint8_t kCompIdVisualInertialOdometry = 197;
constexpr std::uint8_t kMavFrameLocalNed = 1;
constexpr std::uint8_t kMavFrameBodyFrd = 12;
constexpr std::uint8_t kMavFrameLocalFrd = 20;
constexpr std::uint8_t kEstimatorTypeVision = 2;
constexpr std::uint8_t kEstimatorTypeVio = 3;
constexpr std::uint8_t kSeverityError = 3;
constexpr std::uint8_t kSeverityWarning = 4;
constexpr std::uint8_t kSeverityNotice = 5;
constexpr std::uint8_t kSeverityInfo = 6;

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50, kBaseLen = 9, kMaxLen = 9;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.custom_mode), io(m.type), io(m.autopilot), io(m.base_mode), io(m.system_status), io(m.mavlink_version);
  }
};

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39, kBaseLen = 28, kMaxLen = 28;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_boot_ms), io(m.roll), io(m.pitch), io(m.yaw), io(m.rollspeed), io(m.pitchspeed), io(m.yawspeed);
  }
};

struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  static constexpr std::uint8_t kCrcExtra = 246, kBaseLen = 32, kMaxLen = 48;
  std::uint32_t time_boot_ms = 0;
  float q[4] = {1, 0, 0, 0};  // q1..q4 = w, x, y, z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  float repr_offset_q[4] = {};  // extension
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_boot_ms), io(m.q), io(m.rollspeed), io(m.pitchspeed), io(m.yawspeed), io(m.repr_offset_q);
  }
};

struct HighresImu {
  static constexpr std::uint32_t kId = 105;
  static constexpr std::uint8_t kCrcExtra = 93, kBaseLen = 62, kMaxLen = 63;
  std::uint64_t time_usec = 0;
  float acc[3] = {}, gyro[3] = {}, mag[3] = {};  // x, y, z each (m/s^2, rad/s, gauss)
  float abs_pressure = 0, diff_pressure = 0, pressure_alt = 0, temperature = 0;
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;  // extension
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_usec), io(m.acc), io(m.gyro), io(m.mag), io(m.abs_pressure), io(m.diff_pressure);
    io(m.pressure_alt), io(m.temperature), io(m.fields_updated), io(m.id);
  }
};

struct GpsRawInt {
  static constexpr std::uint32_t kId = 24;
  static constexpr std::uint8_t kCrcExtra = 24, kBaseLen = 30, kMaxLen = 52;
  std::uint64_t time_usec = 0;
  std::int32_t lat = 0, lon = 0, alt = 0;  // degE7, degE7, mm
  std::uint16_t eph = 0, epv = 0, vel = 0, cog = 0;
  std::uint8_t fix_type = 0, satellites_visible = 0;
  std::int32_t alt_ellipsoid = 0;  // extensions from here
  std::uint32_t h_acc = 0, v_acc = 0, vel_acc = 0, hdg_acc = 0;
  std::uint16_t yaw = 0;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_usec), io(m.lat), io(m.lon), io(m.alt), io(m.eph), io(m.epv), io(m.vel), io(m.cog);
    io(m.fix_type), io(m.satellites_visible), io(m.alt_ellipsoid), io(m.h_acc), io(m.v_acc);
    io(m.vel_acc), io(m.hdg_acc), io(m.yaw);
  }
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185, kBaseLen = 28, kMaxLen = 28;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_boot_ms), io(m.x), io(m.y), io(m.z), io(m.vx), io(m.vy), io(m.vz);
  }
};

struct Timesync {
  static constexpr std::uint32_t kId = 111;
  static constexpr std::uint8_t kCrcExtra = 34, kBaseLen = 16, kMaxLen = 18;
  std::int64_t tc1 = 0, ts1 = 0;
  std::uint8_t target_system = 0, target_component = 0;  // extensions
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.tc1), io(m.ts1), io(m.target_system), io(m.target_component);
  }
};

struct VisionPositionEstimate {
  static constexpr std::uint32_t kId = 102;
  static constexpr std::uint8_t kCrcExtra = 158, kBaseLen = 32, kMaxLen = 117;
  std::uint64_t usec = 0;
  float x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  float covariance[21] = {};  // extension: upper triangle of the 6x6, row-major
  std::uint8_t reset_counter = 0;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.usec), io(m.x), io(m.y), io(m.z), io(m.roll), io(m.pitch), io(m.yaw), io(m.covariance);
    io(m.reset_counter);
  }
};

struct Odometry {
  static constexpr std::uint32_t kId = 331;
  static constexpr std::uint8_t kCrcExtra = 91, kBaseLen = 230, kMaxLen = 233;
  std::uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;
  float q[4] = {1, 0, 0, 0};  // w, x, y, z
  float vx = 0, vy = 0, vz = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  float pose_covariance[21] = {};
  float velocity_covariance[21] = {};
  std::uint8_t frame_id = kMavFrameLocalNed, child_frame_id = kMavFrameBodyFrd;
  std::uint8_t reset_counter = 0, estimator_type = kEstimatorTypeVision;  // extensions
  std::int8_t quality = 0;                                                  // percent, -1 = failed
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.time_usec), io(m.x), io(m.y), io(m.z), io(m.q), io(m.vx), io(m.vy), io(m.vz), io(m.rollspeed);
    io(m.pitchspeed), io(m.yawspeed), io(m.pose_covariance), io(m.velocity_covariance), io(m.frame_id);
    io(m.child_frame_id), io(m.reset_counter), io(m.estimator_type), io(m.quality);
  }
};

struct StatusText {
  static constexpr std::uint32_t kId = 253;
  static constexpr std::uint8_t kCrcExtra = 83, kBaseLen = 51, kMaxLen = 54;
  std::uint8_t severity = kSeverityInfo;
  char text[50] = {};  // not NUL-terminated when all 50 are used
  std::uint16_t id = 0;  // extensions
  std::uint8_t chunk_seq = 0;
  template <class IO, class M>
  static void fields(IO& io, M& m) {
    io(m.severity), io(m.text), io(m.id), io(m.chunk_seq);
  }
  // Copies at most 50 characters of a NUL-terminated string.
  void setText(const char* s) {
    std::size_t i = 0;
    for (; i < sizeof(text) && s[i] != '\0'; ++i) text[i] = s[i];
    for (; i < sizeof(text); ++i) text[i] = '\0';
  }
};

template <std::size_t N> struct UintOf;
template <> struct UintOf<1> { using type = std::uint8_t; };
template <> struct UintOf<2> { using type = std::uint16_t; };
template <> struct UintOf<4> { using type = std::uint32_t; };
template <> struct UintOf<8> { using type = std::uint64_t; };

// Little-endian field writer/reader over a payload buffer; floats travel as their IEEE bits.
class PayloadWriter {
 public:
  explicit PayloadWriter(std::uint8_t* p) : p_(p) {}
  template <typename T>
  void operator()(const T& v) {
    typename UintOf<sizeof(T)>::type bits;
    std::memcpy(&bits, &v, sizeof(T));  // same size: the value's bits, independent of host order
    for (std::size_t i = 0; i < sizeof(T); ++i) p_[n_++] = static_cast<std::uint8_t>(bits >> (8 * i));
  }
  template <typename T, std::size_t N>
  void operator()(const T (&a)[N]) {
    for (std::size_t i = 0; i < N; ++i) (*this)(a[i]);
  }
  std::size_t size() const { return n_; }

 private:
  std::uint8_t* p_;
  std::size_t n_ = 0;
};

class PayloadReader {
 public:
  explicit PayloadReader(const std::uint8_t* p) : p_(p) {}
  template <typename T>
  void operator()(T& v) {
    using U = typename UintOf<sizeof(T)>::type;
    U bits = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) bits = static_cast<U>(bits | U(U(p_[n_++]) << (8 * i)));
    std::memcpy(&v, &bits, sizeof(T));
  }
  template <typename T, std::size_t N>
  void operator()(T (&a)[N]) {
    for (std::size_t i = 0; i < N; ++i) (*this)(a[i]);
  }
  std::size_t size() const { return n_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_ = 0;
};

// Full-length payload of a message (zeros not yet truncated); returns M::kMaxLen.
template <class M>
std::size_t pack(const M& m, std::uint8_t (&payload)[kMaxPayload]) {
  PayloadWriter w(payload);
  M::fields(w, m);
  return w.size();
}

// Fills *m from a frame of the right id (zero-filled extensions read as 0); false otherwise.
template <class M>
bool unpack(const Frame& f, M* m) {
  if (f.msgid != M::kId) return false;
  PayloadReader r(f.payload);
  M::fields(r, *m);
  return true;
}

// One complete MAVLink 2 frame of message m in `out`; 0 when out is too small.
template <class M>
std::size_t encode(const M& m, const Header& header, Span<std::uint8_t> out) {
  std::uint8_t payload[kMaxPayload];
  const std::size_t len = pack(m, payload);
  return encodeFrame(header, M::kId, M::kCrcExtra, payload, len, out);
}

}  // namespace mapfix::mav
