#pragma once
// Timing helpers and order statistics for the bench programs.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mapfix::bench {

// CPU time of the calling thread (what one core spent on it, immune to other processes' load
// except through caches) and monotonic wall time.
double threadMs();
double wallMs();
std::int64_t wallNs();

struct Stats {
  std::size_t n = 0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  double mean = 0.0;
};

// Nearest-rank percentile (p in [0, 1]) of unsorted samples; 0 when empty.
double percentile(std::vector<double> samples, double p);
Stats summarize(std::vector<double> samples);

// Peak resident set size of this process so far (getrusage ru_maxrss), MiB.
double peakRssMiB();

}  // namespace mapfix::bench
