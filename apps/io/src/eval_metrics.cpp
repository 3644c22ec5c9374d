// mapfix-eval's figures: matching by frame, error statistics, latency, text and JSON summaries.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "mapfix/io/eval.hpp"

namespace mapfix::io {

namespace {

constexpr double kRadToDeg = 57.29577951308232;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string statsJson(const ErrorStats& s) {
  return "{\"count\": " + std::to_string(s.count) + ", \"median\": " + number(s.median) +
         ", \"rmse\": " + number(s.rmse) + ", \"max\": " + number(s.max) + "}";
}

std::string framesJson(const std::vector<std::int64_t>& frames) {
  std::string out = "[";
  for (std::size_t i = 0; i < frames.size(); ++i) out += (i ? ", " : "") + std::to_string(frames[i]);
  return out + "]";
}

// Frames listed compactly for a terminal: at most `limit`, then "... (N more)".
std::string framesText(const std::vector<std::int64_t>& frames, std::size_t limit = 12) {
  std::string out;
  for (std::size_t i = 0; i < frames.size() && i < limit; ++i)
    out += (i ? " " : "") + std::to_string(frames[i]);
  if (frames.size() > limit) out += " ... (" + std::to_string(frames.size() - limit) + " more)";
  return out;
}

void computeStats(EvalSummary* s) {
  std::vector<double> pos, rot, tpos, trot;
  for (const FrameError& f : s->frames) {
    pos.push_back(f.position_m);
    rot.push_back(f.rotation_deg);
    if (f.status == "tracked") {
      tpos.push_back(f.position_m);
      trot.push_back(f.rotation_deg);
    }
  }
  s->position_m = errorStats(pos);
  s->rotation_deg = errorStats(rot);
  s->tracked_position_m = errorStats(tpos);
  s->tracked_rotation_deg = errorStats(trot);
}

}  // namespace

ErrorStats errorStats(std::vector<double> values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  double sum_sq = 0.0;
  for (double v : values) sum_sq += v * v;
  s.rmse = std::sqrt(sum_sq / static_cast<double>(n));
  s.max = values.back();
  return s;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(q * static_cast<double>(values.size()));
  const std::size_t index = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return values[std::min(index, values.size() - 1)];
}

EvalSummary evaluate(const std::vector<PoseRow>& poses, const std::vector<TruthRow>& truth) {
  EvalSummary s;
  s.pose_rows = poses.size();
  s.truth_rows = truth.size();
  for (const char* status : {"tracked", "predicted", "lost", "init"}) s.status_counts[status] = 0;
  std::map<std::int64_t, const TruthRow*> by_frame;
  for (const TruthRow& t : truth) by_frame[t.frame] = &t;
  std::map<std::int64_t, bool> in_poses;
  std::vector<double> ms;
  for (const PoseRow& p : poses) {
    ++s.status_counts[p.status];
    in_poses[p.frame] = true;
    if (p.track_ms >= 0.0) ms.push_back(p.track_ms);
    const auto t = by_frame.find(p.frame);
    if (t == by_frame.end()) {
      s.missing_in_truth.push_back(p.frame);
      continue;
    }
    if (p.status == "lost" || !p.camera_T_model.isFinite()) {
      ++s.lost_or_no_pose;
      s.no_pose_frames.push_back(p.frame);
      continue;
    }
    FrameError f;
    f.frame = p.frame;
    f.status = p.status;
    f.position_m = positionError(p.camera_T_model, t->second->camera_T_model);
    f.rotation_deg = rotationErrorRad(p.camera_T_model, t->second->camera_T_model) * kRadToDeg;
    f.centre_est_model = p.camera_T_model.originOfInverse();
    f.centre_true_model = t->second->camera_T_model.originOfInverse();
    s.frames.push_back(f);
  }
  for (const TruthRow& t : truth) {
    if (in_poses.count(t.frame) == 0) s.missing_in_poses.push_back(t.frame);
  }
  std::sort(s.frames.begin(), s.frames.end(),
            [](const FrameError& a, const FrameError& b) { return a.frame < b.frame; });
  std::sort(s.missing_in_truth.begin(), s.missing_in_truth.end());
  std::sort(s.no_pose_frames.begin(), s.no_pose_frames.end());
  computeStats(&s);
  s.track_ms_count = ms.size();
  s.track_ms_median = errorStats(ms).median;
  s.track_ms_p99 = percentile(ms, 0.99);
  return s;
}

std::string summaryJson(const EvalSummary& s) {
  std::ostringstream o;
  o << "{\n  \"pose_rows\": " << s.pose_rows << ",\n  \"truth_rows\": " << s.truth_rows
    << ",\n  \"status\": {";
  bool first = true;
  for (const auto& kv : s.status_counts) {
    o << (first ? "" : ", ") << "\"" << kv.first << "\": " << kv.second;
    first = false;
  }
  o << "},\n  \"evaluated_frames\": " << s.frames.size() << ",\n  \"lost_or_no_pose\": " << s.lost_or_no_pose
    << ",\n  \"missing_in_truth\": " << framesJson(s.missing_in_truth)
    << ",\n  \"missing_in_poses\": " << framesJson(s.missing_in_poses)
    << ",\n  \"position_error_m\": " << statsJson(s.position_m)
    << ",\n  \"rotation_error_deg\": " << statsJson(s.rotation_deg)
    << ",\n  \"tracked_position_error_m\": " << statsJson(s.tracked_position_m)
    << ",\n  \"tracked_rotation_error_deg\": " << statsJson(s.tracked_rotation_deg)
    << ",\n  \"track_ms\": {\"count\": " << s.track_ms_count << ", \"median\": " << number(s.track_ms_median)
    << ", \"p99\": " << number(s.track_ms_p99) << "},\n  \"frames\": [";
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const FrameError& f = s.frames[i];
    o << (i ? ",\n    " : "\n    ") << "{\"frame\": " << f.frame << ", \"status\": \"" << f.status
      << "\", \"position_m\": " << number(f.position_m) << ", \"rotation_deg\": " << number(f.rotation_deg)
      << "}";
  }
  o << (s.frames.empty() ? "]\n}\n" : "\n  ]\n}\n");
  return o.str();
}

std::string summaryText(const EvalSummary& s) {
  std::ostringstream o;
  char line[256];
  o << "frames: " << s.pose_rows << " pose rows, " << s.truth_rows << " truth rows, " << s.frames.size()
    << " evaluated\nstatus:";
  for (const auto& kv : s.status_counts) o << " " << kv.first << " " << kv.second;
  o << "\n";
  if (!s.missing_in_truth.empty())
    o << "missing in truth (" << s.missing_in_truth.size() << "): " << framesText(s.missing_in_truth) << "\n";
  if (!s.missing_in_poses.empty())
    o << "missing in poses (" << s.missing_in_poses.size() << "): " << framesText(s.missing_in_poses) << "\n";
  if (s.lost_or_no_pose > 0)
    o << "matched frames without a pose (lost or empty): " << s.lost_or_no_pose << "\n";
  auto row = [&](const char* what, const ErrorStats& e, double scale, const char* unit) {
    std::snprintf(line, sizeof(line), "%-24s n=%-5zu median %.4f %s  rmse %.4f %s  max %.4f %s\n", what,
                  e.count, e.median * scale, unit, e.rmse * scale, unit, e.max * scale, unit);
    o << line;
  };
  row("position error", s.position_m, 1000.0, "mm");
  row("rotation error", s.rotation_deg, 1.0, "deg");
  row("position error (tracked)", s.tracked_position_m, 1000.0, "mm");
  row("rotation error (tracked)", s.tracked_rotation_deg, 1.0, "deg");
  std::snprintf(line, sizeof(line), "track_ms: n=%zu median %.3f ms  p99 %.3f ms\n", s.track_ms_count,
                s.track_ms_median, s.track_ms_p99);
  o << line;
  return o.str();
}

}  // namespace mapfix::io
