#pragma once
// MAVLink v2 framing (v1 tolerated on input): CRC-16/MCRF4XX with CRC_EXTRA, trailing-zero
// truncation on send, zero-fill on receive, resynchronization after garbage. Pure: no OS headers,
// no heap, so core-side code and the fuzzer can use it as well as the UART link (docs/MAVLINK.md).
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"

namespace mapfix::mav {

constexpr std::uint8_t kMagicV1 = 0xFE;
constexpr std::uint8_t kMagicV2 = 0xFD;
constexpr std::uint8_t kIncompatSigned = 0x01;  // the only incompat flag MAVLink 2 defines
constexpr std::size_t kMaxPayload = 255;
constexpr std::size_t kHeaderV2 = 10;  // magic .. msgid
constexpr std::size_t kHeaderV1 = 6;
constexpr std::size_t kSignatureLen = 13;
constexpr std::size_t kMaxFrame = kHeaderV2 + kMaxPayload + 2 + kSignatureLen;  // 280

// CRC-16/MCRF4XX (X.25 polynomial, reflected, init 0xFFFF, no final xor), as the MAVLink spec.
constexpr std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}
constexpr std::uint16_t kCrcInit = 0xFFFF;
std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = kCrcInit);

// What the parser needs per message id: CRC_EXTRA and the full (with extensions) payload length.
struct MessageInfo {
  std::uint32_t id = 0;
  std::uint8_t crc_extra = 0;
  std::uint8_t max_len = 0;   // base + extension fields
  std::uint8_t base_len = 0;  // MAVLink 1 fields only
};
// The messages this codec knows (mavlink_messages.hpp); nullptr for any other id.
const MessageInfo* findMessage(std::uint32_t msgid);

struct Frame {
  std::uint8_t version = 2;
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::uint8_t len = 0;  // payload bytes on the wire (before zero-fill)
  // Zero-filled past `len` to the full length, so truncated extension fields read as 0.
  std::uint8_t payload[kMaxPayload] = {};
};

struct ParserStats {
  std::uint32_t frames = 0;       // delivered, CRC good
  std::uint32_t v1_frames = 0;    // of which MAVLink 1
  std::uint32_t crc_errors = 0;   // known message, bad checksum
  std::uint32_t unknown = 0;      // message id not in the table (cannot be checked: rescanned)
  std::uint32_t bad_length = 0;   // longer than the message allows, or bad incompat flags
  std::uint32_t garbage_bytes = 0;  // bytes skipped while looking for a start byte
};

// Byte-at-a-time parser. push() calls on_frame(const Frame&) for every frame that completes with a
// good CRC. A frame that fails (bad CRC, unknown id, bad length) is not simply dropped: its bytes
// after the start byte are rescanned, so a real frame hidden behind a false start byte is found.
class Parser {
 public:
  template <typename OnFrame>
  void push(std::uint8_t byte, OnFrame&& on_frame) {
    queue_[0] = byte;
    qhead_ = 0;
    qtail_ = 1;
    while (qhead_ < qtail_) {
      if (step(queue_[qhead_++]) == StepResult::kFrame) on_frame(static_cast<const Frame&>(frame_));
    }
  }
  template <typename OnFrame>
  void push(Span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    for (std::uint8_t b : bytes) push(b, on_frame);
  }
  const ParserStats& stats() const { return stats_; }
  void reset();

 private:
  enum class StepResult { kNone, kFrame };
  StepResult step(std::uint8_t byte);
  std::size_t expectedLength() const;
  StepResult finish();
  void rescan();

  std::uint8_t buf_[kMaxFrame] = {};
  std::size_t n_ = 0;
  // Bytes to feed again after a failed frame; at most one frame's worth (see rescan()).
  std::uint8_t queue_[kMaxFrame + 1] = {};
  std::size_t qhead_ = 0;
  std::size_t qtail_ = 0;
  Frame frame_;
  ParserStats stats_;
};

struct Header {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 1;
};

// Writes one MAVLink 2 frame into `out`, trailing zero bytes of the payload removed (the first
// byte is always kept). Returns the frame size, or 0 when `out` is too small or len > 255.
std::size_t encodeFrame(const Header& header, std::uint32_t msgid, std::uint8_t crc_extra,
                        const std::uint8_t* payload, std::size_t len, Span<std::uint8_t> out);
// The same as MAVLink 1 (msgid < 256, no truncation); for tests of the v1 input path.
std::size_t encodeFrameV1(const Header& header, std::uint8_t msgid, std::uint8_t crc_extra,
                          const std::uint8_t* payload, std::size_t len, Span<std::uint8_t> out);

}  // namespace mapfix::mav
