// libFuzzer target for the MAVLink parser (hal/include/mapfix/hal/mavlink.hpp): any byte stream,
// fed one byte at a time. Checks: no crash and no read past the buffer (ASan), every delivered
// frame is a known message with a length it allows and re-encodes to a frame that parses back to
// the same payload, and after enough non-start bytes the parser is resynchronized: a good frame
// appended after the input is always delivered.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "mapfix/hal/mavlink.hpp"
#include "mapfix/hal/mavlink_messages.hpp"

using namespace mapfix;
using namespace mapfix::mav;

namespace {
void checkFrame(const Frame& f) {
  const MessageInfo* info = findMessage(f.msgid);
  if (info == nullptr || f.len > info->max_len) std::abort();
  for (std::size_t i = f.len; i < kMaxPayload; ++i) {
    if (f.payload[i] != 0) std::abort();  // zero-fill
  }
  std::uint8_t buf[kMaxFrame];
  const std::size_t n = encodeFrame(Header{f.seq, f.sysid, f.compid}, f.msgid, info->crc_extra, f.payload, f.len,
                                    Span<std::uint8_t>(buf, sizeof(buf)));
  if (n == 0) std::abort();
  Parser again;
  int got = 0;
  again.push(Span<const std::uint8_t>(buf, n), [&](const Frame& g) {
    if (g.msgid != f.msgid || std::memcmp(g.payload, f.payload, kMaxPayload) != 0) std::abort();
    ++got;
  });
  if (got != 1) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Parser p;
  for (std::size_t i = 0; i < size; ++i) p.push(data[i], checkFrame);
  // Any frame begun inside the input ends within kMaxFrame bytes of its end, so after that many
  // zeros (never a start byte) the parser must be idle again.
  for (std::size_t i = 0; i < 2 * kMaxFrame; ++i) p.push(std::uint8_t(0), checkFrame);
  Heartbeat hb;
  hb.custom_mode = 0xC0FFEE;
  std::uint8_t buf[kMaxFrame];
  const std::size_t n = encode(hb, Header{77, 1, 1}, Span<std::uint8_t>(buf, sizeof(buf)));
  int found = 0;
  p.push(Span<const std::uint8_t>(buf, n), [&](const Frame& f) {
    checkFrame(f);
    found += f.msgid == Heartbeat::kId && f.seq == 77;
  });
  if (found != 1) std::abort();
  return 0;
}
