#include "mapfix/bench/report.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

namespace mapfix::bench {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// JSON has no NaN or infinity: those become null.
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string machineJson(const Machine& m) {
  return "{\"cpu\": " + quoted(m.cpu) + ", \"cores\": " + std::to_string(m.cores) + ", \"loadavg\": [" +
         number(m.loadavg[0]) + ", " + number(m.loadavg[1]) + ", " + number(m.loadavg[2]) +
         "], \"compiler\": " + quoted(m.compiler) + ", \"build_type\": " + quoted(m.build_type) +
         ", \"arch\": " + quoted(m.arch) + ", \"date_utc\": " + quoted(m.date_utc) + "}";
}

double targetQuantity(const Report& report, const Result& r) {
  if (r.target_of == "ratio") return report.ratio(r);
  if (r.target_of == "p99") return r.stats.p99;
  if (r.target_of == "max") return r.has_stats ? r.stats.max : r.value;
  return r.central();  // "median" or "value"
}

}  // namespace

Report::Report(std::string bench, int argc, char** argv) : bench_(std::move(bench)), machine_(machineInfo()) {
  for (int i = 0; i < argc; ++i) command_ += (i > 0 ? " " : "") + std::string(argv[i]);
}

Result& Report::add(const std::string& name, const std::string& group, const std::string& method,
                    const std::string& unit, const Stats& stats) {
  Result& r = addValue(name, group, method, unit, 0.0);
  r.has_stats = true;
  r.stats = stats;
  return r;
}

Result& Report::addValue(const std::string& name, const std::string& group, const std::string& method,
                         const std::string& unit, double value) {
  Result r;
  r.name = name;
  r.group = group;
  r.method = method;
  r.unit = unit;
  r.value = value;
  results_.push_back(r);
  return results_.back();
}

const Result* Report::find(const std::string& name) const {
  for (const Result& r : results_)
    if (r.name == name) return &r;
  return nullptr;
}

double Report::ratio(const Result& r) const {
  const Result* anchor = r.ratio_to.empty() ? nullptr : find(r.ratio_to);
  if (anchor == nullptr || anchor->central() == 0.0) return 0.0;
  return r.central() / anchor->central();
}

bool Report::met(const Result& r) const {
  const double q = targetQuantity(*this, r);
  if (r.target_of == "ratio" && ratio(r) == 0.0) return false;  // no anchor measured: not shown to be met
  return r.target_op == ">=" ? q >= r.target_bound : q <= r.target_bound;
}

bool Report::write(const std::string& path, std::string* error) const {
  std::string s = "{\n  \"bench\": " + quoted(bench_) + ",\n  \"schema\": 1,\n  \"command\": " + quoted(command_) +
                  ",\n  \"machine\": " + machineJson(machine_) + ",\n  \"notes\": [";
  for (std::size_t i = 0; i < notes_.size(); ++i) s += (i ? ", " : "") + quoted(notes_[i]);
  s += "],\n  \"results\": [";
  for (std::size_t i = 0; i < results_.size(); ++i) {
    const Result& r = results_[i];
    s += std::string(i ? "," : "") + "\n    {\"name\": " + quoted(r.name) + ", \"group\": " + quoted(r.group) +
         ", \"method\": " + quoted(r.method) + ", \"unit\": " + quoted(r.unit);
    if (r.has_stats) {
      s += ", \"n\": " + std::to_string(r.stats.n) + ", \"median\": " + number(r.stats.median) +
           ", \"p99\": " + number(r.stats.p99) + ", \"max\": " + number(r.stats.max);
    } else {
      s += ", \"value\": " + number(r.value);
    }
    if (!r.ratio_to.empty()) s += ", \"ratio_to\": " + quoted(r.ratio_to) + ", \"ratio\": " + number(ratio(r));
    if (!r.target_of.empty()) {
      s += ", \"target\": " + quoted(r.target_of + " " + r.target_op + " " + number(r.target_bound)) +
           ", \"met\": " + (met(r) ? "true" : "false");
    }
    s += "}";
  }
  s += "\n  ]\n}\n";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(s.data(), 1, s.size(), f) == s.size();
  if (std::fclose(f) != 0 || !written) {
    *error = path + ": write failed";
    return false;
  }
  return true;
}

bool takeJsonFlag(int* argc, char** argv, std::string* path) {
  bool found = false;
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < *argc) {
      *path = argv[++i];
      found = true;
    } else {
      argv[out++] = argv[i];
    }
  }
  *argc = out;
  return found;
}

}  // namespace mapfix::bench
