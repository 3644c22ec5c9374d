// mapfix-eval's SVG plot, written by hand (no plotting dependency): a top view of the camera
// centres and two error-over-frame panels, with ticks, labels and a status legend.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "mapfix/io/eval.hpp"

namespace mapfix::io {

namespace {

constexpr double kWidth = 900;
constexpr double kHeight = 1090;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double span() const { return hi - lo; }
  // Never empty or zero-width, so every mapping below is defined.
  Range padded(double fraction) const {
    Range r = *this;
    if (!std::isfinite(r.lo)) r.lo = r.hi = 0.0;
    const double pad = r.span() > 0 ? fraction * r.span() : 0.5 * std::max(1e-3, std::fabs(r.lo));
    r.lo -= pad;
    r.hi += pad;
    return r;
  }
};

// A plotting rectangle in pixels with the data ranges it shows (y grows upwards in data).
struct Panel {
  double x0, y0, w, h;
  Range x, y;
  double px(double v) const { return x0 + (v - x.lo) / x.span() * w; }
  double py(double v) const { return y0 + h - (v - y.lo) / y.span() * h; }
};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", std::fabs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

// 1, 2 or 5 times a power of ten, giving about `count` intervals.
double tickStep(const Range& r, int count) {
  const double raw = r.span() / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

const char* statusColour(const std::string& status) {
  if (status == "tracked") return "#1f77b4";
  if (status == "predicted") return "#ff7f0e";
  if (status == "init") return "#7f7f7f";
  return "#d62728";  // lost
}

void text(std::ostringstream& o, double x, double y, const std::string& s, const char* anchor = "middle",
          int size = 12, const char* extra = "") {
  o << "<text x=\"" << fmt(x) << "\" y=\"" << fmt(y) << "\" font-size=\"" << size << "\" text-anchor=\""
    << anchor << "\" " << extra << ">" << s << "</text>\n";
}

void axes(std::ostringstream& o, const Panel& p, const std::string& title, const std::string& xlabel,
          const std::string& ylabel) {
  o << "<rect x=\"" << fmt(p.x0) << "\" y=\"" << fmt(p.y0) << "\" width=\"" << fmt(p.w) << "\" height=\""
    << fmt(p.h) << "\" fill=\"white\" stroke=\"black\"/>\n";
  const double sx = tickStep(p.x, 8);
  for (double v = std::ceil(p.x.lo / sx) * sx; v <= p.x.hi; v += sx) {
    o << "<line x1=\"" << fmt(p.px(v)) << "\" y1=\"" << fmt(p.y0) << "\" x2=\"" << fmt(p.px(v)) << "\" y2=\""
      << fmt(p.y0 + p.h) << "\" stroke=\"#e0e0e0\"/>\n";
    text(o, p.px(v), p.y0 + p.h + 16, label(v));
  }
  const double sy = tickStep(p.y, 5);
  for (double v = std::ceil(p.y.lo / sy) * sy; v <= p.y.hi; v += sy) {
    o << "<line x1=\"" << fmt(p.x0) << "\" y1=\"" << fmt(p.py(v)) << "\" x2=\"" << fmt(p.x0 + p.w)
      << "\" y2=\"" << fmt(p.py(v)) << "\" stroke=\"#e0e0e0\"/>\n";
    text(o, p.x0 - 6, p.py(v) + 4, label(v), "end");
  }
  text(o, p.x0 + p.w / 2, p.y0 - 10, title, "middle", 14, "font-weight=\"bold\"");
  text(o, p.x0 + p.w / 2, p.y0 + p.h + 34, xlabel);
  const std::string rot = "transform=\"rotate(-90 " + fmt(p.x0 - 52) + " " + fmt(p.y0 + p.h / 2) + ")\"";
  text(o, p.x0 - 52, p.y0 + p.h / 2, ylabel, "middle", 12, rot.c_str());
}

void polyline(std::ostringstream& o, const std::vector<Eigen::Vector2d>& pts, const char* colour,
              double width) {
  if (pts.empty()) return;
  o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width << "\" points=\"";
  for (const Eigen::Vector2d& q : pts) o << fmt(q.x()) << "," << fmt(q.y()) << " ";
  o << "\"/>\n";
}

void dot(std::ostringstream& o, double x, double y, const char* colour, double r = 2.5) {
  o << "<circle cx=\"" << fmt(x) << "\" cy=\"" << fmt(y) << "\" r=\"" << r << "\" fill=\"" << colour
    << "\"/>\n";
}

// The two axes other than `up`, or the two along which the truth spreads most.
void planeAxes(const EvalSummary& s, int up, int* a, int* b) {
  if (up < 0 || up > 2) {
    Range r[3];
    for (const FrameError& f : s.frames)
      for (int i = 0; i < 3; ++i) r[i].add(f.centre_true_model(i));
    up = 0;
    for (int i = 1; i < 3; ++i) {
      if (r[i].padded(0).span() < r[up].padded(0).span()) up = i;
    }
  }
  *a = up == 0 ? 1 : 0;
  *b = up == 2 ? 1 : 2;
}

// Equal scale on both axes: widen the range whose metres-per-pixel is smaller.
void equalAspect(Panel* p) {
  const double sx = p->x.span() / p->w;
  const double sy = p->y.span() / p->h;
  Range& r = sx < sy ? p->x : p->y;
  const double want = std::max(sx, sy) * (sx < sy ? p->w : p->h);
  const double mid = 0.5 * (r.lo + r.hi);
  r.lo = mid - want / 2;
  r.hi = mid + want / 2;
}

void topView(std::ostringstream& o, const EvalSummary& s, int up) {
  int a = 0, b = 2;
  planeAxes(s, up, &a, &b);
  Panel p{90, 40, 780, 480, Range(), Range()};
  for (const FrameError& f : s.frames) {
    p.x.add(f.centre_true_model(a));
    p.x.add(f.centre_est_model(a));
    p.y.add(f.centre_true_model(b));
    p.y.add(f.centre_est_model(b));
  }
  p.x = p.x.padded(0.05);
  p.y = p.y.padded(0.05);
  equalAspect(&p);
  const char* names = "xyz";
  axes(o, p, "Camera centre, top view (truth vs estimate)", std::string(1, names[a]) + " (m, model frame)",
       std::string(1, names[b]) + " (m, model frame)");
  std::vector<Eigen::Vector2d> truth, est;
  for (const FrameError& f : s.frames) {
    truth.emplace_back(p.px(f.centre_true_model(a)), p.py(f.centre_true_model(b)));
    est.emplace_back(p.px(f.centre_est_model(a)), p.py(f.centre_est_model(b)));
  }
  polyline(o, truth, "black", 2.0);
  polyline(o, est, "#1f77b4", 1.0);
  for (std::size_t i = 0; i < s.frames.size(); ++i)
    dot(o, est[i].x(), est[i].y(), statusColour(s.frames[i].status));
}

Range frameRange(const EvalSummary& s) {
  Range r;
  for (const FrameError& f : s.frames) r.add(static_cast<double>(f.frame));
  for (std::int64_t f : s.no_pose_frames) r.add(static_cast<double>(f));
  return r.padded(0.02);
}

// One error-over-frame panel; `value` picks the error, `scale` converts it to the shown unit.
template <typename Value>
void errorPanel(std::ostringstream& o, const EvalSummary& s, double y0, const std::string& title,
                const std::string& ylabel, Value value) {
  Panel p{90, y0, 780, 170, frameRange(s), Range()};
  p.y.add(0.0);
  for (const FrameError& f : s.frames) p.y.add(value(f));
  p.y.hi = p.y.hi > 0 ? p.y.hi * 1.08 : 1.0;
  axes(o, p, title, "frame", ylabel);
  std::vector<Eigen::Vector2d> pts;
  for (const FrameError& f : s.frames) pts.emplace_back(p.px(static_cast<double>(f.frame)), p.py(value(f)));
  polyline(o, pts, "#1f77b4", 1.0);
  for (std::size_t i = 0; i < s.frames.size(); ++i)
    dot(o, pts[i].x(), pts[i].y(), statusColour(s.frames[i].status));
  // Frames with no pose (lost) sit on the axis as red crosses.
  for (std::int64_t f : s.no_pose_frames)
    text(o, p.px(static_cast<double>(f)), p.y0 + p.h - 2, "x", "middle", 12, "fill=\"#d62728\"");
}

void legend(std::ostringstream& o, double y) {
  double x = 90;
  o << "<line x1=\"" << x << "\" y1=\"" << y - 4 << "\" x2=\"" << x + 24 << "\" y2=\"" << y - 4
    << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
  text(o, x + 30, y, "truth", "start");
  x += 90;
  for (const char* status : {"tracked", "predicted", "init", "lost"}) {
    dot(o, x + 6, y - 4, statusColour(status), 4);
    text(o, x + 16, y, std::string(status) + (std::string(status) == "lost" ? " (x: no pose)" : ""), "start");
    x += std::string(status) == "predicted" ? 100 : 80;
  }
}

}  // namespace

std::string plotSvg(const EvalSummary& s, int up_axis) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
    << kWidth << "\" height=\"" << kHeight << "\" viewBox=\"0 0 " << kWidth << " " << kHeight
    << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>\n";
  topView(o, s, up_axis);
  const bool mm = s.position_m.max < 0.5;
  errorPanel(o, s, 590, "Position error (camera centre)", mm ? "error (mm)" : "error (m)",
             [mm](const FrameError& f) { return f.position_m * (mm ? 1000.0 : 1.0); });
  errorPanel(o, s, 840, "Rotation error", "error (deg)", [](const FrameError& f) { return f.rotation_deg; });
  legend(o, kHeight - 12);
  o << "</svg>\n";
  return o.str();
}

}  // namespace mapfix::io
