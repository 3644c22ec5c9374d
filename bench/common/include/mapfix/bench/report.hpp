#pragma once
// The JSON report every bench program writes with --json FILE (convention in docs/BENCHMARKS.md;
// scripts/bench_report.py renders it):
//
//   {"bench": NAME, "schema": 1, "command": ..., "machine": {...}, "notes": [...],
//    "results": [{"name", "group", "method", "unit", "n", "median", "p99", "max" | "value",
//                 "ratio_to", "ratio", "target", "met"}, ...]}
//
// A ratio is always median (or value) of this result over that of `ratio_to`, both measured in
// the same run, so machine load cancels to first order.
#include <string>
#include <vector>

#include "mapfix/bench/stats.hpp"

namespace mapfix::bench {

struct Machine {
  std::string cpu;         // /proc/cpuinfo "model name" (or "Hardware"/"unknown")
  int cores = 0;           // online CPUs
  double loadavg[3] = {0, 0, 0};
  std::string compiler;    // of this program
  std::string build_type;  // CMAKE_BUILD_TYPE of the bench library
  std::string arch;        // uname machine
  std::string date_utc;    // ISO 8601
};
Machine machineInfo();
std::string describe(const Machine& m);  // one line for the human-readable output

struct Result {
  std::string name;    // unique in a report
  std::string group;   // rows of one table in docs/BENCHMARKS.md
  std::string method;
  std::string unit;
  bool has_stats = false;
  Stats stats;
  double value = 0.0;  // when !has_stats
  std::string ratio_to;
  // Optional target: `target_of` ("ratio", "median", "p99", "max", "value") `target_op` ("<=", ">=")
  // `target_bound`; "met" is evaluated when the report is written.
  std::string target_of, target_op;
  double target_bound = 0.0;

  double central() const { return has_stats ? stats.median : value; }
  Result& ratioTo(const std::string& other) { ratio_to = other; return *this; }
  Result& target(const std::string& of, const std::string& op, double bound) {
    target_of = of;
    target_op = op;
    target_bound = bound;
    return *this;
  }
};

class Report {
 public:
  // Records the command line and the machine (load average at start).
  Report(std::string bench, int argc, char** argv);
  Result& add(const std::string& name, const std::string& group, const std::string& method, const std::string& unit,
              const Stats& stats);
  Result& addValue(const std::string& name, const std::string& group, const std::string& method,
                   const std::string& unit, double value);
  void note(const std::string& line) { notes_.push_back(line); }
  void setBench(const std::string& bench) { bench_ = bench; }  // e.g. a cross build's run under qemu
  const Machine& machine() const { return machine_; }
  const Result* find(const std::string& name) const;
  // Ratio of `r` to its ratio_to (0 when absent or the anchor is 0).
  double ratio(const Result& r) const;
  bool met(const Result& r) const;
  // Writes the JSON file; false with a message.
  bool write(const std::string& path, std::string* error) const;

 private:
  std::string bench_, command_;
  Machine machine_;
  std::vector<std::string> notes_;
  std::vector<Result> results_;
};

// Removes "--json FILE" from argv (so a bench's own parser never sees it); true when present.
bool takeJsonFlag(int* argc, char** argv, std::string* path);

}  // namespace mapfix::bench
