// mapfix-bench-visp: run ViSP's model-based tracker on a reference data set and write the poses in
// mapfix-track's CSV format (frame,status,r11..tz,track_ms), timing only vpMbGenericTracker::track.
//
//   mapfix-bench-visp --dataset castle|cube [--mode edge|edge+klt] [--data DIR] --out FILE.csv
//
// Castle-simu is initialized from its frame-1 ground truth and tracked on frames 1..40 with the
// data set's own chateau.xml settings; mbt/cube from cube.0.pos with cube.xml, frames 0..217.
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/io/vpImageIo.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Dataset {
  std::string config, init_pose;  // init_pose: 4x4 text (castle) or ViSP .pos (cube)
  std::vector<std::string> models;
  std::vector<vpHomogeneousMatrix> placements;
  std::string image_pattern;
  int first = 0, last = 0;
  bool pose_is_pos = false;
};

std::string framePath(const std::string& pattern, int i) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, pattern.c_str(), i);
  return buf;
}

Dataset castle(const std::string& root) {
  const std::string d = root + "/mbt-depth/Castle-simu/";
  Dataset s;
  s.config = d + "Config/chateau.xml";
  s.init_pose = d + "CameraPose/Camera_001.txt";
  s.models = {d + "Models/chateau.cao", d + "Models/cube.cao"};
  vpHomogeneousMatrix cube_placement;  // as ViSP's own regression test places the cube
  cube_placement[0][0] = -1; cube_placement[0][3] = -0.2;
  cube_placement[1][1] = 0;  cube_placement[1][2] = 1; cube_placement[1][3] = 0.12;
  cube_placement[2][1] = 1;  cube_placement[2][2] = 0; cube_placement[2][3] = -0.15;
  s.placements = {vpHomogeneousMatrix(), cube_placement};
  s.image_pattern = d + "Images/Image_%04d.pgm";
  s.first = 1;
  s.last = 40;
  return s;
}

Dataset cube(const std::string& root) {
  const std::string d = root + "/mbt/";
  Dataset s;
  s.config = d + "cube.xml";
  s.init_pose = d + "cube.0.pos";
  s.pose_is_pos = true;
  s.models = {d + "cube.cao"};
  s.placements = {vpHomogeneousMatrix()};
  s.image_pattern = d + "cube/image%04d.pgm";
  s.first = 0;
  s.last = 217;
  return s;
}

bool readInitPose(const Dataset& s, vpHomogeneousMatrix* cMo) {
  std::ifstream in(s.init_pose);
  if (!in) return false;
  if (s.pose_is_pos) {
    vpPoseVector p;
    for (unsigned i = 0; i < 6; ++i) in >> p[i];
    *cMo = vpHomogeneousMatrix(p);
  } else {
    for (unsigned r = 0; r < 4; ++r)
      for (unsigned c = 0; c < 4; ++c) in >> (*cMo)[r][c];
  }
  return bool(in);
}

void writeRow(std::FILE* out, int frame, const char* status, const vpHomogeneousMatrix& m, double ms) {
  std::fprintf(out, "%d,%s", frame, status);
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 4; ++c) std::fprintf(out, ",%.9g", m[r][c]);
  std::fprintf(out, ",%.4f\n", ms);
}

int usage() {
  std::fprintf(stderr, "usage: mapfix-bench-visp --dataset castle|cube [--mode edge|edge+klt] [--data DIR] --out FILE.csv\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dataset, mode = "edge", out_path, root = "/usr/share/visp-images-data/ViSP-images";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--dataset") dataset = v;
    else if (k == "--mode") mode = v;
    else if (k == "--out") out_path = v;
    else if (k == "--data") root = v;
    else return usage();
  }
  if ((dataset != "castle" && dataset != "cube") || (mode != "edge" && mode != "edge+klt") || out_path.empty())
    return usage();
  const Dataset s = dataset == "castle" ? castle(root) : cube(root);

  vpMbGenericTracker tracker(1, mode == "edge" ? vpMbGenericTracker::EDGE_TRACKER
                                               : vpMbGenericTracker::EDGE_TRACKER | vpMbGenericTracker::KLT_TRACKER);
  try {
    tracker.loadConfigFile(s.config, false);
    for (std::size_t i = 0; i < s.models.size(); ++i) tracker.loadModel(s.models[i], false, s.placements[i]);
  } catch (const vpException& e) {
    std::fprintf(stderr, "mapfix-bench-visp: cannot load %s: %s\n", dataset.c_str(), e.getMessage());
    return 1;
  }
  tracker.setDisplayFeatures(false);
  vpHomogeneousMatrix cMo;
  if (!readInitPose(s, &cMo)) {
    std::fprintf(stderr, "mapfix-bench-visp: cannot read %s\n", s.init_pose.c_str());
    return 1;
  }
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "mapfix-bench-visp: cannot write %s: %s\n", out_path.c_str(), std::strerror(errno));
    return 1;
  }
  std::fprintf(out, "frame,status,r11,r12,r13,tx,r21,r22,r23,ty,r31,r32,r33,tz,track_ms\n");
  std::vector<double> times_ms;
  vpImage<unsigned char> image;
  for (int f = s.first; f <= s.last; ++f) {
    try {
      vpImageIo::read(image, framePath(s.image_pattern, f));
      if (f == s.first) tracker.initFromPose(image, cMo);
      const auto t0 = std::chrono::steady_clock::now();
      tracker.track(image);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      tracker.getPose(cMo);
      times_ms.push_back(ms);
      writeRow(out, f, "tracked", cMo, ms);
    } catch (const vpException& e) {
      std::fprintf(stderr, "frame %d: %s\n", f, e.getMessage());
      writeRow(out, f, "lost", cMo, 0.0);
    }
  }
  std::fclose(out);
  std::sort(times_ms.begin(), times_ms.end());
  const double median = times_ms.empty() ? 0.0 : times_ms[times_ms.size() / 2];
  std::printf("visp %s %s: %zu frames, track median %.3f ms, max %.3f ms -> %s\n", mode.c_str(), dataset.c_str(),
              times_ms.size(), median, times_ms.empty() ? 0.0 : times_ms.back(), out_path.c_str());
  return 0;
}
