// mapfix-bench-resection: the space resections (core/include/mapfix/resection) against OpenCV on
// the same problems in the same run, one thread, thread CPU time per solve, methods interleaved
// problem by problem (so machine load hits all alike):
//
//   P2P, 20 points: camera 700 px, 640x480, points at random pixels and depths 3-30 m, 0.5 px noise,
//     started from the truth perturbed by 0.1 m / 1 deg per axis (a tracker's prediction):
//       mapfix P2P (double, and the float variant), cv::solvePnPRefineLM from the same start (the
//       "tiny LM refinement"), cv::solvePnP SOLVEPNP_ITERATIVE and SOLVEPNP_SQPNP (no start needed);
//   L2L, 4 lines (2 horizontal, 2 vertical edges of a building 15-30 m away) and P2L, 8 points on
//     those 4 lines, from the same kind of start.
// Targets (issue 5): L2L 4 lines <= 10 us, P2L 8 points <= 20 us, P2P 20 points <= 10 us and at or
// below the tiny LM refinement.
//
//   mapfix-bench-resection [--problems N] [--json FILE]
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "mapfix/bench/report.hpp"
#include "mapfix/geometry/so3.hpp"
#include "mapfix/resection/l2l.hpp"
#include "mapfix/resection/p2l.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix/resection/p2p_float.hpp"

namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr int kPoints = 20;

mapfix::Intrinsics camera700() {
  mapfix::Intrinsics k;
  k.fx = k.fy = 700;
  k.cx = 320;
  k.cy = 240;
  k.width = 640;
  k.height = 480;
  return k;
}

mapfix::Pose perturb(const mapfix::Pose& p, std::mt19937& rng, double sigma_t, double sigma_r) {
  std::normal_distribution<double> n(0.0, 1.0);
  mapfix::Vector6d delta;
  for (int i = 0; i < 6; ++i) delta[i] = n(rng) * (i < 3 ? sigma_t : sigma_r);
  return mapfix::retract(p, delta);
}

mapfix::Pose randomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d r = mapfix::expSO3(Vec3(n(rng), n(rng), n(rng)));
  return mapfix::Pose(r, Vec3(5 * n(rng), 5 * n(rng), 5 * n(rng)));
}

struct Errors {
  double position_m, rotation_deg;
};

Errors poseError(const mapfix::Pose& estimate, const mapfix::Pose& truth) {
  const double angle = mapfix::logSO3(estimate.rotation * truth.rotation.transpose()).norm();
  return {(estimate.originOfInverse() - truth.originOfInverse()).norm(), angle * 180.0 / kPi};
}

// One P2P problem: points at random pixels and depths, their noisy images, OpenCV's copies.
struct P2pProblem {
  mapfix::Pose truth, start;
  std::vector<mapfix::PointObservation> obs;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
};

P2pProblem makeP2p(std::mt19937& rng, const mapfix::Camera& camera) {
  P2pProblem p;
  p.truth = randomPose(rng);
  p.start = perturb(p.truth, rng, 0.1, kPi / 180);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), depth(3, 30);
  std::normal_distribution<double> noise(0.0, 0.5);
  const mapfix::Pose model_T_camera = p.truth.inverse();
  const mapfix::Intrinsics& k = camera.intrinsics();
  for (int i = 0; i < kPoints; ++i) {
    const double z = depth(rng);
    const Vec3 p_camera((u(rng) - k.cx) / k.fx * z, (v(rng) - k.cy) / k.fy * z, z);
    mapfix::PointObservation ob;
    ob.p_model = model_T_camera.apply(p_camera);
    Eigen::Vector2d uv;
    (void)camera.project(p_camera, &uv);
    ob.uv_px = uv + Eigen::Vector2d(noise(rng), noise(rng));
    ob.sigma_px = 0.5;
    p.obs.push_back(ob);
    p.object.emplace_back(ob.p_model.x(), ob.p_model.y(), ob.p_model.z());
    p.image.emplace_back(ob.uv_px.x(), ob.uv_px.y());
  }
  return p;
}

// A building's two horizontal roof edges and two vertical corners, 15-30 m away, seen across the
// corner between two facades (the seed's tracker matches two horizontal and two vertical lines).
struct LineProblem {
  mapfix::Pose truth, start;
  std::vector<mapfix::Line3> lines;
  std::vector<mapfix::LinePointObservation> points;  // 2 per line
  std::vector<mapfix::LineObservation> image_lines;
};

LineProblem makeLines(std::mt19937& rng, const mapfix::Camera& camera) {
  LineProblem p;
  const double w = 12, d = 8, h = 10;
  // The roof edges of the two facades in view (y = 0 and x = w) and the far vertical corner of each.
  const std::pair<Vec3, Vec3> edges[4] = {
      {{0, 0, h}, {w, 0, h}}, {{w, 0, h}, {w, d, h}}, {{0, 0, 0}, {0, 0, h}}, {{w, d, 0}, {w, d, h}}};
  std::uniform_real_distribution<double> az(-1.4, -0.2), el(0.15, 0.5), dist(15, 30), roll(-0.2, 0.2);
  const double a = az(rng), e = el(rng);
  const Vec3 target(w / 2, d / 2, h / 2);
  const Vec3 eye =
      target + dist(rng) * Vec3(std::cos(a) * std::cos(e), std::sin(a) * std::cos(e), std::sin(e));
  const Vec3 f = (target - eye).normalized(), r = f.cross(Vec3::UnitZ()).normalized();
  Eigen::Matrix3d rot;
  rot.row(0) = r;
  rot.row(1) = f.cross(r);
  rot.row(2) = f;
  rot = mapfix::expSO3(Vec3(0, 0, roll(rng))) * rot;
  p.truth = mapfix::Pose(rot, -rot * eye);
  p.start = perturb(p.truth, rng, 0.1, kPi / 180);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (const auto& edge : edges) {
    double t0 = 0, t1 = 0;
    const mapfix::Line3 line = *mapfix::Line3::fromTwoPoints(edge.first, edge.second, &t0, &t1);
    Eigen::Vector2d uv[2];
    for (int k = 0; k < 2; ++k) {
      const Vec3 pm = edge.first + (0.2 + 0.6 * k) * (edge.second - edge.first);
      (void)camera.project(p.truth.apply(pm), &uv[k]);
      uv[k] += Eigen::Vector2d(noise(rng), noise(rng));
      mapfix::LinePointObservation ob;
      ob.uv_px = uv[k];
      ob.line = std::uint32_t(p.lines.size());
      ob.sigma_px = 0.5;
      p.points.push_back(ob);
    }
    mapfix::LineObservation lo;
    lo.line_model = line;
    lo.t0 = t0;
    lo.t1 = t1;
    lo.image_line = mapfix::imageLineThrough(uv[0], uv[1]);
    lo.sigma_px = 0.5;
    p.image_lines.push_back(lo);
    p.lines.push_back(line);
  }
  return p;
}

// Per method: thread CPU time per solve and the errors against the truth.
struct Samples {
  std::vector<double> us, position_m, rotation_deg;
  int failures = 0;
  std::map<std::string, int> reasons;  // why the failures failed
  double iterations = 0;               // summed over mapfix solves (LM steps tried)

  // Times solve() (which returns the estimated pose and a status) and records its errors.
  void run(const mapfix::Pose& truth, const std::function<mapfix::Status(mapfix::Pose*)>& solve) {
    mapfix::Pose estimate;
    const double t0 = mapfix::bench::threadMs();
    const mapfix::Status status = solve(&estimate);
    us.push_back((mapfix::bench::threadMs() - t0) * 1e3);
    if (!mapfix::ok(status)) {
      ++failures;
      ++reasons[mapfix::statusString(status)];
      return;
    }
    const Errors e = poseError(estimate, truth);
    position_m.push_back(e.position_m);
    rotation_deg.push_back(e.rotation_deg);
  }
};

mapfix::Pose fromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  const Vec3 w(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  return mapfix::Pose(mapfix::expSO3(w), Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

void toCv(const mapfix::Pose& p, cv::Mat* rvec, cv::Mat* tvec) {
  const Vec3 w = mapfix::logSO3(p.rotation);
  *rvec = (cv::Mat_<double>(3, 1) << w.x(), w.y(), w.z());
  *tvec = (cv::Mat_<double>(3, 1) << p.translation.x(), p.translation.y(), p.translation.z());
}

struct Method {
  std::string name, label;
  Samples samples;
};

double median(std::vector<double> v) {
  return v.empty() ? 0.0 : mapfix::bench::percentile(std::move(v), 0.5);
}

void printRow(const Method& m, double anchor_us) {
  const mapfix::bench::Stats s = mapfix::bench::summarize(m.samples.us);
  std::printf("  %-40s %8.2f %8.2f %7.2f %12.4f %12.4f %5d\n", m.label.c_str(), s.median, s.p99,
              anchor_us > 0 ? s.median / anchor_us : 0.0, median(m.samples.position_m) * 1e3,
              median(m.samples.rotation_deg), m.samples.failures);
  if (m.samples.iterations > 0) {
    std::printf("    %.2f LM steps per solve\n", m.samples.iterations / double(m.samples.us.size()));
  }
  for (const auto& [reason, count] : m.samples.reasons) std::printf("    %d x %s\n", count, reason.c_str());
}

void addRows(mapfix::bench::Report* report, const std::string& group, const std::vector<Method>& methods,
             const std::string& anchor, double target_us) {
  std::printf("%s\n  %-40s %8s %8s %7s %12s %12s %5s\n", group.c_str(), "method", "med us", "p99 us", "ratio",
              "pos err mm", "rot err deg", "fail");
  double anchor_us = 0;
  for (const Method& m : methods) {
    if (m.name == anchor) anchor_us = mapfix::bench::summarize(m.samples.us).median;
  }
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const Method& m = methods[i];
    printRow(m, anchor_us);
    mapfix::bench::Result& r =
        report->add(m.name, group, m.label, "us", mapfix::bench::summarize(m.samples.us));
    if (!anchor.empty() && m.name != anchor) r.ratioTo(anchor);
    if (i == 0 && target_us > 0) r.target("median", "<=", target_us);
    report->addValue(m.name + "/position_error", group + ", median error", m.label + ": position", "mm",
                     median(m.samples.position_m) * 1e3);
    report->addValue(m.name + "/rotation_error", group + ", median error", m.label + ": rotation", "deg",
                     median(m.samples.rotation_deg));
  }
}

// P2P: ours (double and float) against OpenCV's three, problem by problem.
void benchP2p(int problems, std::mt19937& rng, mapfix::bench::Report* report) {
  const mapfix::Camera camera(camera700());
  mapfix::P2pResection p2p;
  mapfix::P2pResectionF p2p_float;
  mapfix::ScalarP2pResection<double> p2p_scalar_double;
  std::vector<unsigned char> memory(mapfix::P2pResectionF::arenaBytes(kPoints) +
                                    mapfix::ScalarP2pResection<double>::arenaBytes(kPoints));
  mapfix::Arena arena(memory.data(), memory.size());
  if (!mapfix::ok(p2p.init(kPoints)) || !mapfix::ok(p2p_float.init(arena, kPoints)) ||
      !mapfix::ok(p2p_scalar_double.init(arena, kPoints))) {
    return;
  }
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 700, 0, 320, 0, 700, 240, 0, 0, 1);
  const cv::Mat no_distortion;
  std::vector<Method> m = {{"p2p/mapfix", "mapfix P2P (double), from the start", {}},
                           {"p2p/mapfix_float", "mapfix P2P (float), from the start", {}},
                           {"p2p/opencv_refine_lm", "cv::solvePnPRefineLM, from the start", {}},
                           {"p2p/opencv_iterative", "cv::solvePnP ITERATIVE (no start)", {}},
                           {"p2p/opencv_sqpnp", "cv::solvePnP SQPNP (no start)", {}},
                           {"p2p/mapfix_scalar_double", "mapfix P2P (float's code in double)", {}}};
  for (int i = 0; i < problems; ++i) {
    const P2pProblem p = makeP2p(rng, camera);
    const mapfix::Span<const mapfix::PointObservation> obs(p.obs.data(), p.obs.size());
    m[0].samples.run(p.truth, [&](mapfix::Pose* out) {
      const mapfix::ResectionResult r = p2p.solve(camera, obs, p.start);
      *out = r.camera_T_model;
      m[0].samples.iterations += r.summary.iterations;
      return r.summary.status;
    });
    m[1].samples.run(p.truth, [&](mapfix::Pose* out) {
      const mapfix::ResectionResult r = p2p_float.solve(camera, obs, p.start);
      *out = r.camera_T_model;
      m[1].samples.iterations += r.summary.iterations;
      return r.summary.status;
    });
    m[5].samples.run(p.truth, [&](mapfix::Pose* out) {
      const mapfix::ResectionResult r = p2p_scalar_double.solve(camera, obs, p.start);
      *out = r.camera_T_model;
      m[5].samples.iterations += r.summary.iterations;
      return r.summary.status;
    });
    cv::Mat rvec, tvec;
    toCv(p.start, &rvec, &tvec);
    m[2].samples.run(p.truth, [&](mapfix::Pose* out) {
      cv::solvePnPRefineLM(p.object, p.image, k, no_distortion, rvec, tvec);
      *out = fromCv(rvec, tvec);
      return mapfix::Status::kOk;
    });
    const int flags[2] = {cv::SOLVEPNP_ITERATIVE, cv::SOLVEPNP_SQPNP};
    for (int f = 0; f < 2; ++f) {
      m[std::size_t(3 + f)].samples.run(p.truth, [&](mapfix::Pose* out) {
        cv::Mat r, t;
        const bool ok = cv::solvePnP(p.object, p.image, k, no_distortion, r, t, false, flags[f]);
        if (ok) *out = fromCv(r, t);
        return ok ? mapfix::Status::kOk : mapfix::Status::kNotConverged;
      });
    }
  }
  addRows(report, "P2P, 20 points, 0.5 px noise", m, "p2p/opencv_refine_lm", 10.0);
}

void benchLines(int problems, std::mt19937& rng, mapfix::bench::Report* report) {
  const mapfix::Camera camera(camera700());
  std::vector<unsigned char> memory(1 << 16);
  mapfix::Arena arena(memory.data(), memory.size());
  mapfix::L2lResection l2l;
  mapfix::P2lResection p2l;
  if (!mapfix::ok(l2l.init(arena, 4)) || !mapfix::ok(p2l.init(arena, 8, 4))) return;
  std::vector<Method> l = {{"l2l/mapfix", "mapfix L2L, 4 lines", {}}};
  std::vector<Method> pl = {{"p2l/mapfix", "mapfix P2L, 8 points on 4 lines", {}}};
  for (int i = 0; i < problems; ++i) {
    const LineProblem p = makeLines(rng, camera);
    l[0].samples.run(p.truth, [&](mapfix::Pose* out) {
      const mapfix::ResectionResult r =
          l2l.solve(camera, {p.image_lines.data(), p.image_lines.size()}, p.start);
      *out = r.camera_T_model;
      l[0].samples.iterations += r.summary.iterations;
      return r.summary.status;
    });
    pl[0].samples.run(p.truth, [&](mapfix::Pose* out) {
      const mapfix::ResectionResult r =
          p2l.solve(camera, {p.lines.data(), p.lines.size()}, {p.points.data(), p.points.size()}, p.start);
      *out = r.camera_T_model;
      pl[0].samples.iterations += r.summary.iterations;
      return r.summary.status;
    });
  }
  addRows(report, "L2L, 4 lines, 0.5 px noise", l, "", 10.0);
  addRows(report, "P2L, 8 points on 4 lines, 0.5 px noise", pl, "", 20.0);
}

}  // namespace

int main(int argc, char** argv) {
  mapfix::bench::Report report("resection", argc, argv);
  std::string json;
  mapfix::bench::takeJsonFlag(&argc, argv, &json);
  int problems = 2000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--problems" && i + 1 < argc) {
      problems = std::max(10, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: mapfix-bench-resection [--problems N] [--json FILE]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);
  std::printf("%s\n", mapfix::bench::describe(report.machine()).c_str());
  std::mt19937 rng(20261213);
  benchP2p(problems, rng, &report);
  benchLines(problems, rng, &report);
  report.note("thread CPU time per solve over " + std::to_string(problems) +
              " random problems, methods interleaved; errors are medians of the camera-centre distance and "
              "the rotation angle to the truth; ratio = median time / that of cv::solvePnPRefineLM");
  std::string error;
  if (!json.empty() && !report.write(json, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  return 0;
}
