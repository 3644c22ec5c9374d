// Peer program of the node-mavlink interop test (interop.js):
//   mavlink_interop emit FRAMES.bin EXPECT.json   encode every message type, write the frames and
//                                                 the values by field name
//   mavlink_interop decode FRAMES.bin             parse, print each decoded message by field name
// The name -> member lists below are written independently of the structs' wire-order fields()
// lists, so a field out of place on the wire shows up as a mismatch in the node script.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"

using namespace mapfix;
using namespace mapfix::mav;

namespace {

class Json {
 public:
  Json& operator()(const char* k, double v) {
    key(k);
    if (std::isnan(v)) {
      s_ += "null";
    } else {
      char b[40];
      std::snprintf(b, sizeof(b), "%.9g", v);
      s_ += b;
    }
    return *this;
  }
  Json& operator()(const char* k, float v) { return (*this)(k, double(v)); }
  Json& operator()(const char* k, std::uint8_t v) { return integer(k, std::to_string(v)); }
  Json& operator()(const char* k, std::int8_t v) { return integer(k, std::to_string(v)); }
  Json& operator()(const char* k, std::uint16_t v) { return integer(k, std::to_string(v)); }
  Json& operator()(const char* k, std::int32_t v) { return integer(k, std::to_string(v)); }
  Json& operator()(const char* k, std::uint32_t v) { return integer(k, std::to_string(v)); }
  // 64-bit values as strings: JSON numbers are doubles and would lose the low bits.
  Json& operator()(const char* k, std::uint64_t v) { return integer(k, "\"" + std::to_string(v) + "\""); }
  Json& operator()(const char* k, std::int64_t v) { return integer(k, "\"" + std::to_string(v) + "\""); }
  template <std::size_t N>
  Json& operator()(const char* k, const float (&a)[N]) {
    key(k);
    s_ += "[";
    for (std::size_t i = 0; i < N; ++i) {
      Json e;
      e("v", a[i]);
      s_ += (i ? "," : "") + e.s_.substr(4);
    }
    s_ += "]";
    return *this;
  }
  Json& text(const char* k, const char* t, std::size_t n) {
    key(k);
    s_ += "\"";
    for (std::size_t i = 0; i < n && t[i] != '\0'; ++i) s_ += t[i];
    s_ += "\"";
    return *this;
  }
  std::string str() const { return "{" + s_ + "}"; }

 private:
  void key(const char* k) {
    if (!s_.empty()) s_ += ",";
    s_ += "\"";
    s_ += k;
    s_ += "\":";
  }
  Json& integer(const char* k, const std::string& v) {
    key(k);
    s_ += v;
    return *this;
  }
  std::string s_;
};

std::string json(const Heartbeat& m) {
  return Json()("custom_mode", m.custom_mode)("type", m.type)("autopilot", m.autopilot)("base_mode", m.base_mode)(
             "system_status", m.system_status)("mavlink_version", m.mavlink_version)
      .str();
}
std::string json(const Attitude& m) {
  return Json()("time_boot_ms", m.time_boot_ms)("roll", m.roll)("pitch", m.pitch)("yaw", m.yaw)(
             "rollspeed", m.rollspeed)("pitchspeed", m.pitchspeed)("yawspeed", m.yawspeed)
      .str();
}
std::string json(const AttitudeQuaternion& m) {
  return Json()("time_boot_ms", m.time_boot_ms)("q1", m.q[0])("q2", m.q[1])("q3", m.q[2])("q4", m.q[3])(
             "rollspeed", m.rollspeed)("pitchspeed", m.pitchspeed)("yawspeed", m.yawspeed)("repr_offset_q",
                                                                                         m.repr_offset_q)
      .str();
}
std::string json(const HighresImu& m) {
  return Json()("time_usec", m.time_usec)("xacc", m.acc[0])("yacc", m.acc[1])("zacc", m.acc[2])("xgyro", m.gyro[0])(
             "ygyro", m.gyro[1])("zgyro", m.gyro[2])("xmag", m.mag[0])("ymag", m.mag[1])("zmag", m.mag[2])(
             "abs_pressure", m.abs_pressure)("diff_pressure", m.diff_pressure)("pressure_alt", m.pressure_alt)(
             "temperature", m.temperature)("fields_updated", m.fields_updated)("id", m.id)
      .str();
}
std::string json(const GpsRawInt& m) {
  return Json()("time_usec", m.time_usec)("lat", m.lat)("lon", m.lon)("alt", m.alt)("eph", m.eph)("epv", m.epv)(
             "vel", m.vel)("cog", m.cog)("fix_type", m.fix_type)("satellites_visible", m.satellites_visible)(
             "alt_ellipsoid", m.alt_ellipsoid)("h_acc", m.h_acc)("v_acc", m.v_acc)("vel_acc", m.vel_acc)(
             "hdg_acc", m.hdg_acc)("yaw", m.yaw)
      .str();
}
std::string json(const LocalPositionNed& m) {
  return Json()("time_boot_ms", m.time_boot_ms)("x", m.x)("y", m.y)("z", m.z)("vx", m.vx)("vy", m.vy)("vz", m.vz)
      .str();
}
std::string json(const Timesync& m) {
  return Json()("tc1", m.tc1)("ts1", m.ts1)("target_system", m.target_system)("target_component",
                                                                              m.target_component)
      .str();
}
std::string json(const VisionPositionEstimate& m) {
  return Json()("usec", m.usec)("x", m.x)("y", m.y)("z", m.z)("roll", m.roll)("pitch", m.pitch)("yaw", m.yaw)(
             "covariance", m.covariance)("reset_counter", m.reset_counter)
      .str();
}
std::string json(const Odometry& m) {
  return Json()("time_usec", m.time_usec)("x", m.x)("y", m.y)("z", m.z)("q", m.q)("vx", m.vx)("vy", m.vy)(
             "vz", m.vz)("rollspeed", m.rollspeed)("pitchspeed", m.pitchspeed)("yawspeed", m.yawspeed)(
             "pose_covariance", m.pose_covariance)("velocity_covariance", m.velocity_covariance)(
             "frame_id", m.frame_id)("child_frame_id", m.child_frame_id)("reset_counter", m.reset_counter)(
             "estimator_type", m.estimator_type)("quality", m.quality)
      .str();
}
std::string json(const StatusText& m) {
  return Json().text("text", m.text, sizeof(m.text))("severity", m.severity)("id", m.id)("chunk_seq", m.chunk_seq)
      .str();
}

std::string record(std::uint32_t id, const Header& h, const std::string& fields) {
  char b[96];
  std::snprintf(b, sizeof(b), "{\"id\":%u,\"seq\":%u,\"sysid\":%u,\"compid\":%u,\"fields\":", unsigned(id),
                unsigned(h.seq), unsigned(h.sysid), unsigned(h.compid));
  return b + fields + "}";
}

struct Emitter {
  std::vector<std::uint8_t> bytes;
  std::vector<std::string> records;
  Header header{0, 1, kCompIdVisualInertialOdometry};
  template <class M>
  void add(const M& m) {
    std::uint8_t buf[kMaxFrame];
    const std::size_t n = encode(m, header, Span<std::uint8_t>(buf, sizeof(buf)));
    bytes.insert(bytes.end(), buf, buf + n);
    records.push_back(record(M::kId, header, json(m)));
    ++header.seq;
  }
};

// Values with every byte of a field in use where possible, plus variants whose extensions are zero
// (so truncation cuts into them) and a negative quality.
void emitAll(Emitter& e) {
  Heartbeat hb;
  hb.type = kMavTypeOnboardController, hb.autopilot = kMavAutopilotInvalid, hb.system_status = kMavStateActive;
  hb.custom_mode = 0xA1B2C3D4u;
  e.add(hb);
  Odometry od;
  od.time_usec = 0x0123456789ABCDEFull, od.x = 12.5f, od.y = -3.25f, od.z = -41.f;
  od.q[0] = 0.9238795f, od.q[1] = 0.f, od.q[2] = 0.f, od.q[3] = 0.3826834f;
  od.vx = 0.1f, od.vy = -0.2f, od.vz = 0.3f, od.rollspeed = 0.01f, od.pitchspeed = -0.02f, od.yawspeed = 0.03f;
  for (int i = 0; i < 21; ++i) od.pose_covariance[i] = 0.001f * float(i + 1);
  od.velocity_covariance[0] = NAN;
  od.frame_id = kMavFrameLocalFrd, od.reset_counter = 2, od.estimator_type = kEstimatorTypeVision, od.quality = 93;
  e.add(od);
  od.quality = -1, od.frame_id = kMavFrameLocalNed, od.reset_counter = 255;
  e.add(od);
  od.quality = 0, od.estimator_type = 0, od.reset_counter = 0;  // all three extensions truncated
  e.add(od);
  VisionPositionEstimate vpe;
  vpe.usec = 1700000000123456ull, vpe.x = 1.f, vpe.y = 2.f, vpe.z = -3.f, vpe.roll = 0.1f, vpe.pitch = -0.2f;
  vpe.yaw = 3.1f;
  for (int i = 0; i < 21; ++i) vpe.covariance[i] = (i % 3 == 0) ? 0.04f : 0.f;
  vpe.reset_counter = 7;
  e.add(vpe);
  vpe.reset_counter = 0, vpe.covariance[20] = 0.f;  // truncation inside the covariance array
  e.add(vpe);
  Timesync ts;
  ts.tc1 = 1234567890123456789ll, ts.ts1 = -987654321012345678ll, ts.target_system = 1, ts.target_component = 1;
  e.add(ts);
  ts.target_system = 0, ts.target_component = 0;
  e.add(ts);
  StatusText st;
  st.severity = kSeverityWarning;
  st.setText("mapfix: lost track, relocalizing");
  e.add(st);
  st.setText("01234567890123456789012345678901234567890123456789");  // all 50 characters used
  st.id = 513, st.chunk_seq = 1;
  e.add(st);
  // The decode-side messages too, so both directions cover all ten.
  Attitude att;
  att.time_boot_ms = 987654, att.roll = 0.5f, att.pitch = -0.25f, att.yaw = 3.f, att.rollspeed = 1e-3f;
  att.pitchspeed = -2e-3f, att.yawspeed = 4e-3f;
  e.add(att);
  AttitudeQuaternion aq;
  aq.time_boot_ms = 55, aq.q[0] = 0.7071068f, aq.q[1] = 0.7071068f, aq.repr_offset_q[3] = 1.f, aq.yawspeed = 0.5f;
  e.add(aq);
  HighresImu imu;
  imu.time_usec = 99, imu.acc[2] = -9.80665f, imu.gyro[0] = 0.01f, imu.mag[1] = 0.2f, imu.temperature = 21.5f;
  imu.fields_updated = 0x1FFF, imu.id = 2;
  e.add(imu);
  GpsRawInt gps;
  gps.time_usec = 5, gps.lat = 473977418, gps.lon = -85455939, gps.alt = -12000, gps.eph = 121, gps.epv = 200;
  gps.vel = 65535, gps.cog = 35999, gps.fix_type = 3, gps.satellites_visible = 11, gps.alt_ellipsoid = 48000;
  gps.h_acc = 1500, gps.v_acc = 2500, gps.vel_acc = 300, gps.hdg_acc = 40000, gps.yaw = 9000;
  e.add(gps);
  LocalPositionNed lp;
  lp.time_boot_ms = 4000000000u, lp.x = 1.f, lp.y = -1.f, lp.z = -20.f, lp.vx = 0.5f, lp.vy = 0.25f, lp.vz = -0.125f;
  e.add(lp);
}

template <class M>
bool printIf(const Frame& f) {
  M m;
  if (!unpack(f, &m)) return false;
  Header h{f.seq, f.sysid, f.compid};
  std::printf("%s\n", record(f.msgid, h, json(m)).c_str());
  return true;
}

int decodeFile(const char* path) {
  std::FILE* in = std::fopen(path, "rb");
  if (!in) return 2;
  Parser p;
  int c;
  while ((c = std::fgetc(in)) != EOF) {
    p.push(static_cast<std::uint8_t>(c), [](const Frame& f) {
      printIf<Heartbeat>(f) || printIf<Attitude>(f) || printIf<AttitudeQuaternion>(f) || printIf<HighresImu>(f) ||
          printIf<GpsRawInt>(f) || printIf<LocalPositionNed>(f) || printIf<Timesync>(f) ||
          printIf<VisionPositionEstimate>(f) || printIf<Odometry>(f) || printIf<StatusText>(f);
    });
  }
  std::fclose(in);
  const ParserStats& s = p.stats();
  std::printf("{\"stats\":{\"frames\":%u,\"v1\":%u,\"crc_errors\":%u,\"unknown\":%u,\"bad_length\":%u}}\n", s.frames,
              s.v1_frames, s.crc_errors, s.unknown, s.bad_length);
  return 0;
}

int emitFile(const char* bin, const char* expect) {
  Emitter e;
  emitAll(e);
  std::FILE* out = std::fopen(bin, "wb");
  std::FILE* js = std::fopen(expect, "w");
  if (!out || !js) return 2;
  std::fwrite(e.bytes.data(), 1, e.bytes.size(), out);
  std::fprintf(js, "[\n");
  for (std::size_t i = 0; i < e.records.size(); ++i)
    std::fprintf(js, "%s%s\n", e.records[i].c_str(), i + 1 < e.records.size() ? "," : "");
  std::fprintf(js, "]\n");
  std::fclose(out);
  std::fclose(js);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "emit") == 0) return emitFile(argv[2], argv[3]);
  if (argc == 3 && std::strcmp(argv[1], "decode") == 0) return decodeFile(argv[2]);
  std::fprintf(stderr, "usage: mavlink_interop emit FRAMES.bin EXPECT.json | decode FRAMES.bin\n");
  return 2;
}
