// mapfix-bench-visp: run ViSP's model-based tracker on the reference data sets, print the time of
// every vpMbGenericTracker::track() call, optionally write the poses in mapfix-track's CSV format
// (frame,status,r11..tz,track_ms) and the timings as the bench JSON report.
//
//   mapfix-bench-visp [--dataset castle|cube] [--mode edge|edge+klt] [--data DIR] [--out FILE.csv]
//                     [--json FILE] [--quiet]
//
// Without --dataset/--mode every data set and mode runs. Castle-simu is initialized from its frame-1
// ground truth and tracked on frames 1..40; mbt/cube from cube.0.pos, frames 0..217 (visp_run.hpp).
#include <visp3/io/vpImageIo.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "mapfix/bench/report.hpp"
#include "visp_run.hpp"

namespace {

using mapfix::bench::VispDataset;

void writeRow(std::FILE* out, int frame, const char* status, const vpHomogeneousMatrix& m, double ms) {
  std::fprintf(out, "%d,%s", frame, status);
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 4; ++c) std::fprintf(out, ",%.9g", m[r][c]);
  std::fprintf(out, ",%.4f\n", ms);
}

int usage() {
  std::fprintf(stderr,
               "usage: mapfix-bench-visp [--dataset castle|cube] [--mode edge|edge+klt] [--data DIR] [--out FILE.csv]"
               " [--json FILE] [--quiet]\n");
  return 2;
}

struct Options {
  std::vector<std::string> datasets{"castle", "cube"}, modes{"edge", "edge+klt"};
  std::string out_path, root = "/usr/share/visp-images-data/ViSP-images";
  bool quiet = false;
};

// Tracks one data set in one mode; the per-frame track() times in ms. False with a message.
bool runOne(const VispDataset& d, const std::string& mode, const Options& o, std::vector<double>* times_ms,
            std::string* error) {
  mapfix::bench::VispTracker tracker;
  vpHomogeneousMatrix cMo;
  if (!tracker.load(d, mode, error)) return false;
  if (!mapfix::bench::readVispInitPose(d, &cMo)) {
    *error = "cannot read " + d.init_pose;
    return false;
  }
  std::FILE* out = o.out_path.empty() ? nullptr : std::fopen(o.out_path.c_str(), "w");
  if (!o.out_path.empty() && out == nullptr) {
    *error = "cannot write " + o.out_path + ": " + std::strerror(errno);
    return false;
  }
  if (out) std::fprintf(out, "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,track_ms\n");
  vpImage<unsigned char> image;
  for (int f = d.first; f <= d.last; ++f) {
    try {
      vpImageIo::read(image, mapfix::bench::vispFramePath(d, f));
    } catch (const vpException& e) {
      *error = mapfix::bench::vispFramePath(d, f) + ": " + e.getMessage();
      if (out) std::fclose(out);
      return false;
    }
    if (f == d.first && !tracker.start(image, cMo)) {
      *error = d.name + ": ViSP refused the initial pose";
      if (out) std::fclose(out);
      return false;
    }
    const double ms = tracker.track(image);
    if (ms >= 0.0) times_ms->push_back(ms);
    if (!o.quiet) std::printf("visp %s %s frame %d track_ms %.4f\n", mode.c_str(), d.name.c_str(), f, ms);
    if (out) writeRow(out, f, ms >= 0.0 ? "tracked" : "lost", tracker.pose(), ms >= 0.0 ? ms : 0.0);
  }
  if (out) std::fclose(out);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  mapfix::bench::Report report("visp_baseline", argc, argv);
  std::string json;
  mapfix::bench::takeJsonFlag(&argc, argv, &json);
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (i + 1 >= argc) return usage();
    const std::string v = argv[++i];
    if (k == "--dataset") o.datasets = {v};
    else if (k == "--mode") o.modes = {v};
    else if (k == "--out") o.out_path = v;
    else if (k == "--data") o.root = v;
    else return usage();
  }
  if (!o.out_path.empty() && o.datasets.size() * o.modes.size() != 1) {
    std::fprintf(stderr, "mapfix-bench-visp: --out needs one --dataset and one --mode\n");
    return 2;
  }
  std::printf("%s\n", mapfix::bench::describe(report.machine()).c_str());
  for (const std::string& name : o.datasets) {
    VispDataset d;
    if (!mapfix::bench::vispDataset(name, o.root, &d)) return usage();
    for (const std::string& mode : o.modes) {
      std::vector<double> times;
      std::string error;
      if (!runOne(d, mode, o, &times, &error)) {
        std::fprintf(stderr, "mapfix-bench-visp: %s\n", error.c_str());
        return 1;
      }
      const mapfix::bench::Stats s = mapfix::bench::summarize(times);
      std::printf("visp %s %s: %zu frames, track median %.3f ms, p99 %.3f ms, max %.3f ms%s%s\n", mode.c_str(),
                  name.c_str(), s.n, s.median, s.p99, s.max, o.out_path.empty() ? "" : " -> ", o.out_path.c_str());
      report.add(name + "/visp_" + mode, "ViSP vpMbGenericTracker::track() per frame, " + name, "ViSP 3.5 " + mode,
                 "ms", s);
    }
  }
  report.note("wall time of vpMbGenericTracker::track() alone (image reading outside); frames read from disk");
  std::string error;
  if (!json.empty() && !report.write(json, &error)) {
    std::fprintf(stderr, "mapfix-bench-visp: %s\n", error.c_str());
    return 1;
  }
  return 0;
}
