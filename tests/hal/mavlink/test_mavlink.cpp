#include <cmath>
#include <cstring>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;
using namespace mapfix::mav;

namespace {
struct Collected {
  std::vector<Frame> frames;
  void operator()(const Frame& f) { frames.push_back(f); }
};

std::vector<std::uint8_t> encodeBytes(std::size_t n, const std::uint8_t* buf) {
  return std::vector<std::uint8_t>(buf, buf + n);
}

template <class M>
std::vector<std::uint8_t> frameOf(const M& m, std::uint8_t seq = 0) {
  std::uint8_t buf[kMaxFrame];
  const std::size_t n = encode(m, Header{seq, 1, kCompIdVisualInertialOdometry}, Span<std::uint8_t>(buf, sizeof(buf)));
  REQUIRE(n > 0);
  return encodeBytes(n, buf);
}

std::vector<Frame> parseAll(const std::vector<std::uint8_t>& bytes, Parser* p = nullptr) {
  Parser local;
  Parser& parser = p ? *p : local;
  Collected c;
  for (std::uint8_t b : bytes) parser.push(b, c);
  return c.frames;
}
}  // namespace

TEST_CASE("CRC-16/MCRF4XX check value") {
  const char* s = "123456789";
  CHECK(crc16(reinterpret_cast<const std::uint8_t*>(s), 9) == 0x6F91);
}

TEST_CASE("heartbeat frame layout: header, msgid, payload order, CRC_EXTRA 50") {
  Heartbeat hb;
  hb.custom_mode = 0x04030201;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = kMavAutopilotInvalid;
  hb.system_status = kMavStateActive;
  const auto f = frameOf(hb, 7);
  REQUIRE(f.size() == 10 + 9 + 2);
  CHECK(f[0] == 0xFD);
  CHECK(f[1] == 9);
  CHECK(f[4] == 7);
  CHECK(f[6] == 197);
  CHECK((f[7] | f[8] | f[9]) == 0);
  CHECK(f[10] == 1);
  CHECK(f[13] == 4);
  CHECK(f[14] == 18);
  CHECK(f[15] == 8);
  CHECK(f[17] == 4);
  CHECK(f[18] == 3);
  std::uint16_t crc = crc16(f.data() + 1, 9 + 9);
  crc = crcAccumulate(50, crc);
  CHECK(f[19] == (crc & 0xFF));
  CHECK(f[20] == (crc >> 8));
}

TEST_CASE("every message round-trips through encode and the parser") {
  Odometry od;
  od.time_usec = 123456789012345ull;
  od.x = 1.5f, od.y = -2.25f, od.z = -10.f;
  od.q[0] = 0.5f, od.q[1] = 0.5f, od.q[2] = -0.5f, od.q[3] = 0.5f;
  for (int i = 0; i < 21; ++i) od.pose_covariance[i] = 0.01f * float(i + 1);
  od.velocity_covariance[0] = NAN;
  od.frame_id = kMavFrameLocalFrd;
  od.reset_counter = 3;
  od.quality = 87;
  VisionPositionEstimate vpe;
  vpe.usec = 42, vpe.x = 1, vpe.yaw = 0.3f, vpe.covariance[20] = 0.7f, vpe.reset_counter = 9;
  GpsRawInt gps;
  gps.lat = -473977418, gps.lon = 85455939, gps.alt = 488000, gps.yaw = 35999, gps.h_acc = 1500;
  Timesync ts;
  ts.tc1 = -5, ts.ts1 = 1234567890123456789ll;
  StatusText st;
  st.setText("mapfix: tracking");
  st.severity = kSeverityNotice;

  std::vector<std::uint8_t> bytes;
  for (const auto& f : {frameOf(od), frameOf(vpe), frameOf(gps), frameOf(ts), frameOf(st)})
    bytes.insert(bytes.end(), f.begin(), f.end());
  const auto frames = parseAll(bytes);
  REQUIRE(frames.size() == 5);
  Odometry od2;
  REQUIRE(unpack(frames[0], &od2));
  CHECK(od2.time_usec == od.time_usec);
  CHECK(od2.z == -10.f);
  CHECK(od2.q[2] == -0.5f);
  CHECK(od2.pose_covariance[20] == doctest::Approx(0.21f));
  CHECK(std::isnan(od2.velocity_covariance[0]));
  CHECK(od2.frame_id == kMavFrameLocalFrd);
  CHECK(od2.child_frame_id == kMavFrameBodyFrd);
  CHECK(od2.reset_counter == 3);
  CHECK(od2.quality == 87);
  VisionPositionEstimate vpe2;
  REQUIRE(unpack(frames[1], &vpe2));
  CHECK(vpe2.covariance[20] == 0.7f);
  CHECK(vpe2.reset_counter == 9);
  GpsRawInt gps2;
  REQUIRE(unpack(frames[2], &gps2));
  CHECK(gps2.lat == -473977418);
  CHECK(gps2.yaw == 35999);
  CHECK(gps2.h_acc == 1500);
  Timesync ts2;
  REQUIRE(unpack(frames[3], &ts2));
  CHECK(ts2.tc1 == -5);
  CHECK(ts2.ts1 == 1234567890123456789ll);
  StatusText st2;
  REQUIRE(unpack(frames[4], &st2));
  CHECK(std::strcmp(st2.text, "mapfix: tracking") == 0);
  CHECK(!unpack(frames[4], &ts2));
}

TEST_CASE("trailing zeros are truncated on send and zero-filled on receive") {
  VisionPositionEstimate vpe;
  vpe.usec = 1;
  vpe.x = 2.f;  // everything after x is zero: the payload ends with x's last non-zero byte
  const auto f = frameOf(vpe);
  CHECK(f[1] == 12);  // usec (8) + x's 4 bytes; 2.0f = 0x40000000, last byte non-zero
  Timesync zero;      // all zero: exactly one payload byte stays
  CHECK(frameOf(zero)[1] == 1);
  auto frames = parseAll(f);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].len == 12);
  vpe.covariance[3] = 99.f;
  vpe.reset_counter = 5;
  REQUIRE(unpack(frames[0], &vpe));
  CHECK(vpe.x == 2.f);
  CHECK(vpe.covariance[3] == 0.f);
  CHECK(vpe.reset_counter == 0);
}

TEST_CASE("MAVLink 1 frames are accepted on input") {
  Attitude att;
  att.time_boot_ms = 1000, att.roll = 0.1f, att.yawspeed = -0.2f;
  std::uint8_t payload[kMaxPayload];
  const std::size_t len = pack(att, payload);
  std::uint8_t buf[kMaxFrame];
  const std::size_t n = encodeFrameV1(Header{3, 1, 1}, Attitude::kId, Attitude::kCrcExtra, payload, len,
                                      Span<std::uint8_t>(buf, sizeof(buf)));
  REQUIRE(n == 6 + 28 + 2);
  Parser p;
  const auto frames = parseAll(encodeBytes(n, buf), &p);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].version == 1);
  CHECK(frames[0].seq == 3);
  Attitude att2;
  REQUIRE(unpack(frames[0], &att2));
  CHECK(att2.roll == 0.1f);
  CHECK(att2.yawspeed == -0.2f);
  CHECK(p.stats().v1_frames == 1);
}

TEST_CASE("resynchronizes after garbage, false start bytes and corrupted frames") {
  Heartbeat hb;
  hb.type = kMavTypeOnboardController;
  const auto good = frameOf(hb, 1);
  std::vector<std::uint8_t> bytes = {0x00, 0xFD, 0x13, 0xFE, 0xFD, 0x05, 0xFD};  // false starts
  bytes.insert(bytes.end(), good.begin(), good.end());
  auto bad = frameOf(hb, 2);
  bad[12] ^= 0x40;  // payload bit flip: CRC must fail
  bytes.insert(bytes.end(), bad.begin(), bad.end());
  // A false start whose claimed length swallows the next real frame: the rescan finds it.
  const std::vector<std::uint8_t> false_start = {0xFD, 200, 0, 0, 9, 1, 1, 0x4B, 0x01, 0x00};  // ODOMETRY, len 200
  bytes.insert(bytes.end(), false_start.begin(), false_start.end());
  const auto hidden = frameOf(hb, 3);
  bytes.insert(bytes.end(), hidden.begin(), hidden.end());
  for (int i = 0; i < 200; ++i) bytes.push_back(std::uint8_t(i * 37));  // noise, then a frame
  const auto last = frameOf(hb, 4);
  bytes.insert(bytes.end(), last.begin(), last.end());
  Parser p;
  const auto frames = parseAll(bytes, &p);
  std::vector<int> seqs;
  for (const auto& f : frames) seqs.push_back(f.seq);
  CHECK(seqs == std::vector<int>{1, 3, 4});
  CHECK(p.stats().crc_errors >= 2);  // the flipped frame and the false ODOMETRY start
}

TEST_CASE("signed frames: the 13 signature bytes are consumed, the message delivered") {
  Heartbeat hb;
  auto f = frameOf(hb, 5);
  f[2] = kIncompatSigned;
  std::uint16_t crc = crcAccumulate(Heartbeat::kCrcExtra, crc16(f.data() + 1, 9 + f[1]));
  f[f.size() - 2] = std::uint8_t(crc & 0xFF);
  f[f.size() - 1] = std::uint8_t(crc >> 8);
  for (int i = 0; i < 13; ++i) f.push_back(std::uint8_t(0xFD));  // signature bytes that look like starts
  const auto next = frameOf(hb, 6);
  f.insert(f.end(), next.begin(), next.end());
  const auto frames = parseAll(f);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].incompat_flags == kIncompatSigned);
  CHECK(frames[1].seq == 6);
}

TEST_CASE("unknown message ids and over-long payloads are skipped") {
  std::uint8_t payload[kMaxPayload];
  std::memset(payload, 0x55, sizeof(payload));
  std::uint8_t buf[kMaxFrame];
  std::size_t n = encodeFrame(Header{}, 9999, 0, payload, 3, Span<std::uint8_t>(buf, sizeof(buf)));
  auto bytes = encodeBytes(n, buf);
  n = encodeFrame(Header{}, Heartbeat::kId, Heartbeat::kCrcExtra, payload, 20, Span<std::uint8_t>(buf, sizeof(buf)));
  bytes.insert(bytes.end(), buf, buf + n);
  Heartbeat hb;
  const auto good = frameOf(hb, 8);
  bytes.insert(bytes.end(), good.begin(), good.end());
  Parser p;
  const auto frames = parseAll(bytes, &p);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].seq == 8);
  CHECK(p.stats().unknown == 1);
  CHECK(p.stats().bad_length == 1);
}

TEST_CASE("encodeFrame refuses a buffer that is too small") {
  Odometry od;
  od.quality = 1;
  std::uint8_t small[100];
  CHECK(encode(od, Header{}, Span<std::uint8_t>(small, sizeof(small))) == 0);
}

TEST_CASE("parsing and encoding allocate nothing") {
  Odometry od;
  od.quality = 50;
  const auto f = frameOf(od);
  Parser p;
  std::size_t got = 0, allocs = 0, n = 0;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 10; ++k) {
      for (std::uint8_t b : f) p.push(b, [&](const Frame&) { ++got; });
      std::uint8_t buf[kMaxFrame];
      n += encode(od, Header{}, Span<std::uint8_t>(buf, sizeof(buf)));
    }
    allocs = scope.count();
  }
  CHECK(got == 10);
  CHECK(n == 10 * f.size());
  CHECK(allocs == 0);
}
