// MAVLink framing: see mavlink.hpp. The message table lives in mavlink_messages.cpp.
#include "mapfix/hal/mavlink.hpp"

#include <cstring>

namespace mapfix::mav {

std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crcAccumulate(data[i], crc);
  return crc;
}

void Parser::reset() {
  n_ = 0;
  qhead_ = qtail_ = 0;
  stats_ = ParserStats{};
}

std::size_t Parser::expectedLength() const {
  if (buf_[0] == kMagicV1) return kHeaderV1 + buf_[1] + 2;
  const std::size_t sig = (buf_[2] & kIncompatSigned) ? kSignatureLen : 0;
  return kHeaderV2 + buf_[1] + 2 + sig;
}

Parser::StepResult Parser::step(std::uint8_t byte) {
  if (n_ == 0) {
    if (byte == kMagicV1 || byte == kMagicV2) {
      buf_[n_++] = byte;
    } else {
      ++stats_.garbage_bytes;
    }
    return StepResult::kNone;
  }
  buf_[n_++] = byte;
  const bool v1 = buf_[0] == kMagicV1;
  const std::size_t header = v1 ? kHeaderV1 : kHeaderV2;
  if (n_ == header) {
    // Decide as early as possible whether this can be a frame: a false start byte in garbage
    // almost never carries flags, id and length that all fit, so resync costs little.
    if (!v1 && (buf_[2] & ~kIncompatSigned) != 0) {
      ++stats_.bad_length;
      rescan();
      return StepResult::kNone;
    }
    const std::uint32_t id = v1 ? buf_[5] : (buf_[7] | (std::uint32_t(buf_[8]) << 8) | (std::uint32_t(buf_[9]) << 16));
    const MessageInfo* info = findMessage(id);
    if (info == nullptr) {
      ++stats_.unknown;
      rescan();
      return StepResult::kNone;
    }
    if (buf_[1] > info->max_len) {
      ++stats_.bad_length;
      rescan();
      return StepResult::kNone;
    }
  }
  if (n_ > header && n_ == expectedLength()) return finish();
  return StepResult::kNone;
}

Parser::StepResult Parser::finish() {
  const bool v1 = buf_[0] == kMagicV1;
  const std::size_t header = v1 ? kHeaderV1 : kHeaderV2;
  const std::size_t len = buf_[1];
  Frame& f = frame_;
  f.version = v1 ? 1 : 2;
  f.incompat_flags = v1 ? 0 : buf_[2];
  f.compat_flags = v1 ? 0 : buf_[3];
  f.seq = buf_[v1 ? 2 : 4];
  f.sysid = buf_[v1 ? 3 : 5];
  f.compid = buf_[v1 ? 4 : 6];
  f.msgid = v1 ? buf_[5] : (buf_[7] | (std::uint32_t(buf_[8]) << 8) | (std::uint32_t(buf_[9]) << 16));
  const MessageInfo* info = findMessage(f.msgid);  // non-null: checked at the header
  std::uint16_t crc = crc16(buf_ + 1, header - 1 + len);
  crc = crcAccumulate(info->crc_extra, crc);
  const std::uint16_t wire = static_cast<std::uint16_t>(buf_[header + len] | (buf_[header + len + 1] << 8));
  if (crc != wire) {
    ++stats_.crc_errors;
    rescan();
    return StepResult::kNone;
  }
  f.len = static_cast<std::uint8_t>(len);
  std::memcpy(f.payload, buf_ + header, len);
  std::memset(f.payload + len, 0, kMaxPayload - len);
  ++stats_.frames;
  if (v1) ++stats_.v1_frames;
  n_ = 0;
  return StepResult::kFrame;
}

// The failed frame's bytes after its start byte go back in front of whatever was still queued.
// Both together never exceed one frame plus one byte: bytes only queue up during a rescan, and a
// rescan only re-feeds bytes that were already buffered.
void Parser::rescan() {
  std::size_t k = 1;
  while (k < n_ && buf_[k] != kMagicV1 && buf_[k] != kMagicV2) ++k;
  stats_.garbage_bytes += static_cast<std::uint32_t>(k);
  std::uint8_t merged[sizeof(queue_)];
  std::size_t m = 0;
  for (std::size_t i = k; i < n_; ++i) merged[m++] = buf_[i];
  for (std::size_t i = qhead_; i < qtail_ && m < sizeof(merged); ++i) merged[m++] = queue_[i];
  std::memcpy(queue_, merged, m);
  qhead_ = 0;
  qtail_ = m;
  n_ = 0;
}

namespace {
std::size_t finishFrame(std::uint8_t* out, std::size_t header, std::size_t len, std::uint8_t crc_extra) {
  std::uint16_t crc = crc16(out + 1, header - 1 + len);
  crc = crcAccumulate(crc_extra, crc);
  out[header + len] = static_cast<std::uint8_t>(crc & 0xFF);
  out[header + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return header + len + 2;
}
}  // namespace

std::size_t encodeFrame(const Header& header, std::uint32_t msgid, std::uint8_t crc_extra,
                        const std::uint8_t* payload, std::size_t len, Span<std::uint8_t> out) {
  if (len > kMaxPayload) return 0;
  while (len > 1 && payload[len - 1] == 0) --len;  // MAVLink 2 truncation; byte 0 always stays
  if (out.size() < kHeaderV2 + len + 2) return 0;
  std::uint8_t* o = out.data();
  o[0] = kMagicV2;
  o[1] = static_cast<std::uint8_t>(len);
  o[2] = 0;
  o[3] = 0;
  o[4] = header.seq;
  o[5] = header.sysid;
  o[6] = header.compid;
  o[7] = static_cast<std::uint8_t>(msgid & 0xFF);
  o[8] = static_cast<std::uint8_t>((msgid >> 8) & 0xFF);
  o[9] = static_cast<std::uint8_t>((msgid >> 16) & 0xFF);
  if (len > 0) std::memcpy(o + kHeaderV2, payload, len);
  return finishFrame(o, kHeaderV2, len, crc_extra);
}

std::size_t encodeFrameV1(const Header& header, std::uint8_t msgid, std::uint8_t crc_extra,
                          const std::uint8_t* payload, std::size_t len, Span<std::uint8_t> out) {
  if (len > kMaxPayload || out.size() < kHeaderV1 + len + 2) return 0;
  std::uint8_t* o = out.data();
  o[0] = kMagicV1;
  o[1] = static_cast<std::uint8_t>(len);
  o[2] = header.seq;
  o[3] = header.sysid;
  o[4] = header.compid;
  o[5] = msgid;
  if (len > 0) std::memcpy(o + kHeaderV1, payload, len);
  return finishFrame(o, kHeaderV1, len, crc_extra);
}

}  // namespace mapfix::mav
