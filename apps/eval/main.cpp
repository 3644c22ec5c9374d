// mapfix-eval: compare mapfix-track's poses CSV with a ground-truth CSV (docs/EVAL.md).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "mapfix/io/eval.hpp"

namespace {

const char kUsage[] =
    "usage: mapfix-eval --poses FILE.csv --truth FILE.csv [--plot FILE.svg] [--json FILE.json] [--up AXIS]\n"
    "  --poses  mapfix-track output: frame,status,r11,r12,r13,tx,...,tz,track_ms (camera_T_model)\n"
    "  --truth  ground truth: frame,r11,r12,r13,tx,...,tz (camera_T_model)\n"
    "  --plot   SVG: top view of camera centres and errors over frame number\n"
    "  --json   machine-readable summary and per-frame errors\n"
    "  --up     model up axis (+x -x +y -y +z -z) for the top view; default: the truth's flattest axis\n";

struct Args {
  std::string poses, truth, plot, json;
  int up_axis = -1;
};

int usageError(const std::string& message) {
  std::fprintf(stderr, "mapfix-eval: %s\n%s", message.c_str(), kUsage);
  return 2;
}

bool parseUp(const std::string& s, int* axis) {
  if (s.size() != 2 || (s[0] != '+' && s[0] != '-') || s[1] < 'x' || s[1] > 'z') return false;
  *axis = s[1] - 'x';
  return true;
}

// Returns 0 on success, else the exit code of a usage error (already printed).
int parseArgs(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) return usageError("missing value after " + flag);
    const std::string value = argv[++i];
    if (flag == "--poses")
      a->poses = value;
    else if (flag == "--truth")
      a->truth = value;
    else if (flag == "--plot")
      a->plot = value;
    else if (flag == "--json")
      a->json = value;
    else if (flag == "--up") {
      if (!parseUp(value, &a->up_axis))
        return usageError("--up takes one of +x -x +y -y +z -z, not '" + value + "'");
    } else {
      return usageError("unknown option " + flag);
    }
  }
  if (a->poses.empty() || a->truth.empty()) return usageError("--poses and --truth are required");
  return 0;
}

bool writeFile(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
  out.close();
  if (!out) std::fprintf(stderr, "mapfix-eval: cannot write %s: %s\n", path.c_str(), std::strerror(errno));
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int code = parseArgs(argc, argv, &args)) return code;
  std::vector<mapfix::io::PoseRow> poses;
  std::vector<mapfix::io::TruthRow> truth;
  std::string error;
  if (!mapfix::io::readPosesCsv(args.poses, &poses, &error) ||
      !mapfix::io::readTruthCsv(args.truth, &truth, &error)) {
    std::fprintf(stderr, "mapfix-eval: %s\n", error.c_str());
    return 1;
  }
  const mapfix::io::EvalSummary summary = mapfix::io::evaluate(poses, truth);
  std::fputs(mapfix::io::summaryText(summary).c_str(), stdout);
  bool written = true;
  if (!args.plot.empty()) written &= writeFile(args.plot, mapfix::io::plotSvg(summary, args.up_axis));
  if (!args.json.empty()) written &= writeFile(args.json, mapfix::io::summaryJson(summary));
  return written ? 0 : 1;
}
