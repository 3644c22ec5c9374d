#include <sys/utsname.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

#include "mapfix/bench/report.hpp"

#ifndef MAPFIX_BENCH_BUILD_TYPE
#define MAPFIX_BENCH_BUILD_TYPE "unknown"
#endif

namespace mapfix::bench {
namespace {

// The value of the first "key : value" line of /proc/cpuinfo whose key is `key`.
std::string cpuinfoField(const std::string& key) {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string k = line.substr(0, colon);
    while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
    if (k == key) return line.substr(std::min(line.size(), colon + 2));
  }
  return "";
}

std::string compilerName() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return "unknown";
#endif
}

}  // namespace

Machine machineInfo() {
  Machine m;
  m.cpu = cpuinfoField("model name");
  if (m.cpu.empty()) m.cpu = cpuinfoField("Hardware");
  if (m.cpu.empty()) m.cpu = "unknown";
  m.cores = int(sysconf(_SC_NPROCESSORS_ONLN));
  if (getloadavg(m.loadavg, 3) != 3) m.loadavg[0] = m.loadavg[1] = m.loadavg[2] = -1.0;
  m.compiler = compilerName();
  m.build_type = MAPFIX_BENCH_BUILD_TYPE;
  utsname u{};
  m.arch = uname(&u) == 0 ? u.machine : "unknown";
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  m.date_utc = buf;
  return m;
}

std::string describe(const Machine& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s, %d cores (%s), load average %.2f %.2f %.2f, %s, %s, %s", m.cpu.c_str(), m.cores,
                m.arch.c_str(), m.loadavg[0], m.loadavg[1], m.loadavg[2], m.compiler.c_str(), m.build_type.c_str(),
                m.date_utc.c_str());
  return buf;
}

}  // namespace mapfix::bench
