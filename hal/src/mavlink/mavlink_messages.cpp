// The parser's message table: every message mavlink_messages.hpp defines.
#include "mapfix/hal/mavlink_messages.hpp"

namespace mapfix::mav {

namespace {
template <class M>
constexpr MessageInfo info() {
  return MessageInfo{M::kId, M::kCrcExtra, M::kMaxLen, M::kBaseLen};
}
constexpr MessageInfo kTable[] = {
    info<Heartbeat>(),        info<Attitude>(), info<AttitudeQuaternion>(),     info<HighresImu>(),
    info<GpsRawInt>(),        info<LocalPositionNed>(), info<Timesync>(),       info<VisionPositionEstimate>(),
    info<Odometry>(),         info<StatusText>(),
};
}  // namespace

const MessageInfo* findMessage(std::uint32_t msgid) {
  for (const MessageInfo& m : kTable) {
    if (m.id == msgid) return &m;
  }
  return nullptr;
}

}  // namespace mapfix::mav
