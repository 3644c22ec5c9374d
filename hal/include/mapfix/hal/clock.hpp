#pragma once
// Monotonic time for capture stamps, latency and TIMESYNC (CLOCK_MONOTONIC: the clock V4L2 and
// libcamera stamp buffers with, so capture times and these readings are comparable).
#include <cstdint>

namespace mapfix::hal {

std::int64_t monotonicNs();
inline std::int64_t monotonicUs() { return monotonicNs() / 1000; }
// Sleeps until the monotonic clock reads t_ns (returns early on a signal; the caller loops).
void sleepUntilNs(std::int64_t t_ns);

}  // namespace mapfix::hal
