#include "mapfix/bench/stats.hpp"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <numeric>

namespace mapfix::bench {
namespace {
double clockMs(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
}  // namespace

double threadMs() { return clockMs(CLOCK_THREAD_CPUTIME_ID); }
double wallMs() { return clockMs(CLOCK_MONOTONIC); }
std::int64_t wallNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + std::int64_t(ts.tv_nsec);
}

double percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const double rank = p * double(samples.size() - 1) + 0.5;
  return samples[std::min(samples.size() - 1, std::size_t(rank))];
}

Stats summarize(std::vector<double> samples) {
  Stats s;
  s.n = samples.size();
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  s.median = percentile(samples, 0.5);
  s.p99 = percentile(samples, 0.99);
  s.max = samples.back();
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / double(samples.size());
  return s;
}

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace mapfix::bench
