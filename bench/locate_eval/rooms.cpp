// Seed Tables 7.10 / 7.11 on generated rooms: six rooms with openings and pillars (the model),
// furniture, pictures and lamps (clutter, rendered only), a map off by 3 cm; per room three
// 8-frame yaw sweeps rendered by the core rasterizer; conventional vs enhanced hashing of the
// same sweep panoramas against a database of panoramic grid views.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "eval.hpp"
#include "line_misses.hpp"
#include "mapfix/io/image_file.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/io/sim_scene.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/sim/rasterizer.hpp"
#include "nees.hpp"
#include "rooms_funnel.hpp"
#include "rooms_lost.hpp"
#include "rooms_order.hpp"

namespace mapfix::locate_eval {

namespace {

constexpr double kDeg = 3.14159265358979 / 180.0;
constexpr int kRooms = 6;

struct Room {
  Eigen::Vector3d lo, hi;                // interior
  std::vector<Eigen::Vector4d> pillars;  // x0, y0, x1, y1
};

// A quad whose normal faces `inside` (interior surfaces are seen from the room).
void addQuad(io::SimMesh* mesh, const Eigen::Vector3d (&p)[4], const Eigen::Vector3d& inside,
             std::uint16_t material) {
  std::vector<std::uint32_t> loop;
  for (const Eigen::Vector3d& v : p) loop.push_back(mesh->addVertex(v));
  const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
  if (n.dot(inside - p[0]) < 0) std::reverse(loop.begin(), loop.end());
  (void)mesh->addPolygon(loop, material);
}

// Wall from a to b (floor level) up to height h, with openings [s0, s1] along it (fractions).
void addWall(io::SimMesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double h,
             std::vector<Eigen::Vector2d> openings, const Eigen::Vector3d& inside, std::uint16_t material) {
  std::sort(openings.begin(), openings.end(),
            [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) { return x[0] < y[0]; });
  double from = 0.0;
  openings.emplace_back(1.0, 1.0);
  const Eigen::Vector3d up(0, 0, h);
  for (const Eigen::Vector2d& o : openings) {
    if (o[0] > from + 1e-6) {
      const Eigen::Vector3d p0 = a + from * (b - a), p1 = a + o[0] * (b - a);
      const Eigen::Vector3d quad[4] = {p0, p1, p1 + up, p0 + up};
      addQuad(mesh, quad, inside, material);
    }
    from = o[1];
  }
}

Room addRoom(io::SimScene* scene, int k, std::mt19937_64* rng, const std::uint16_t (&m)[6]) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Room r;
  const double w = 5.0 + 4.0 * u(*rng), d = 4.0 + 3.0 * u(*rng), h = 2.6 + 0.6 * u(*rng);
  r.lo = Eigen::Vector3d(25.0 * k, 0, 0);
  r.hi = r.lo + Eigen::Vector3d(w, d, h);
  const Eigen::Vector3d c = 0.5 * (r.lo + r.hi);
  io::SimMesh& model = scene->tracker_model;
  model.beginGroup("room" + std::to_string(k));
  const Eigen::Vector3d corner[4] = {
      {r.lo.x(), r.lo.y(), 0}, {r.hi.x(), r.lo.y(), 0}, {r.hi.x(), r.hi.y(), 0}, {r.lo.x(), r.hi.y(), 0}};
  const int opening_count = 1 + int(u(*rng) * 2.0);
  std::vector<std::vector<Eigen::Vector2d>> openings(4);
  for (int i = 0; i < opening_count; ++i) {
    const int wall = int(u(*rng) * 4.0) % 4;
    const double s = 0.15 + 0.55 * u(*rng);
    if (openings[wall].empty()) openings[wall].emplace_back(s, s + 0.12 + 0.1 * u(*rng));
  }
  for (int i = 0; i < 4; ++i) addWall(&model, corner[i], corner[(i + 1) % 4], h, openings[i], c, m[0]);
  const Eigen::Vector3d floor_quad[4] = {corner[0], corner[1], corner[2], corner[3]};
  addQuad(&model, floor_quad, c, m[1]);
  const Eigen::Vector3d up(0, 0, h);
  const Eigen::Vector3d ceiling[4] = {corner[0] + up, corner[1] + up, corner[2] + up, corner[3] + up};
  addQuad(&model, ceiling, c, m[2]);
  const int pillar_count = 1 + int(u(*rng) * 3.0);
  for (int i = 0; i < pillar_count; ++i) {
    const double s = 0.3 + 0.3 * u(*rng);
    const double x = r.lo.x() + 0.8 + (w - 1.6 - s) * u(*rng), y = r.lo.y() + 0.8 + (d - 1.6 - s) * u(*rng);
    model.beginGroup("pillar");
    model.addBox(Eigen::Vector3d(x, y, 0), Eigen::Vector3d(x + s, y + s, h), m[3]);
    r.pillars.emplace_back(x, y, x + s, y + s);
    if (std::getenv("MAPFIX_LOCATE_RECALL") != nullptr)
      std::printf("pillar %.2f %.2f %.2f %.2f\n", x, y, x + s, y + s);
  }
  return r;
}

void addClutter(io::SimScene* scene, const Room& r, std::mt19937_64* rng, std::uint16_t furniture,
                std::uint16_t picture) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  io::SimMesh& mesh = scene->rendered;
  for (int i = 0; i < 3; ++i) {  // furniture against the walls
    const double x = r.lo.x() + 0.2 + (r.hi.x() - r.lo.x() - 1.5) * u(*rng);
    const double tall = 0.5 + 0.8 * u(*rng);
    const bool south = u(*rng) < 0.5;
    const double y0 = south ? r.lo.y() + 0.05 : r.hi.y() - 0.65;
    mesh.beginGroup("furniture");
    mesh.addBox(Eigen::Vector3d(x, y0, 0), Eigen::Vector3d(x + 0.6 + 0.6 * u(*rng), y0 + 0.6, tall),
                furniture);
  }
  for (int i = 0; i < 2; ++i) {  // pictures on the east/west walls
    const double y = r.lo.y() + 0.5 + (r.hi.y() - r.lo.y() - 1.5) * u(*rng);
    const double x = i == 0 ? r.lo.x() + 0.01 : r.hi.x() - 0.03;
    mesh.beginGroup("picture");
    mesh.addBox(Eigen::Vector3d(x, y, 1.2),
                Eigen::Vector3d(x + 0.02, y + 0.5 + 0.4 * u(*rng), 1.7 + 0.3 * u(*rng)), picture);
  }
}

bool insidePillar(const Room& r, const Eigen::Vector3d& p, double margin) {
  for (const Eigen::Vector4d& q : r.pillars) {
    if (p.x() > q[0] - margin && p.x() < q[2] + margin && p.y() > q[1] - margin && p.y() < q[3] + margin)
      return true;
  }
  return false;
}

struct Sweep {
  int room = 0;
  std::vector<Pose> truth;
  std::vector<RollPitchYaw> ahrs;
  std::vector<io::GreyImage> images;
};

void debugLines(const LocateQuery& q, const LocateDb& db, const std::vector<int>& view_room, int room,
                const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const Eigen::Vector3d c = truth.centreModel(level_R_model);
  std::printf("room %d sweep: %zu lines, truth centre %.2f %.2f %.2f\n", room + 1, q.lines.size(), c.x(),
              c.y(), c.z());
  for (std::size_t r = 0; r < q.lines.size(); ++r) {
    const QueryLine& ql = q.lines[r];
    double best = 9;
    int best_side = -1;
    double bt = 0, bb = 0;
    for (std::size_t v = 0; v < db.views.size(); ++v) {
      if (view_room[v] != room) continue;
      for (const DbLine& l : db.viewLines(std::uint32_t(v))) {
        const Eigen::Vector2d top = viewCoordinates(
            ViewKind::kPanorama,
            truth.toQuery(level_R_model, Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2])));
        const Eigen::Vector2d bot = viewCoordinates(
            ViewKind::kPanorama,
            truth.toQuery(level_R_model,
                          Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2])));
        const double d = std::abs(
            std::remainder(0.5 * (top.x() + bot.x()) - 0.5 * (ql.top_view.x() + ql.bottom_view.x()), kTwoPi));
        if (d < best) {
          best = d;
          best_side = int(l.side);
          bt = l.top_model[2];
          bb = l.bottom_model[2];
        }
      }
    }
    std::printf(
        "  q%zu az %.3f el [%.2f %.2f] side %d frame %u | nearest db az diff %.3f side %d el [%.2f %.2f]\n",
        r, 0.5 * (ql.top_view.x() + ql.bottom_view.x()), ql.top_view.y(), ql.bottom_view.y(), int(ql.side),
        ql.frame, best, best_side, bt, bb);
  }
}

// MAPFIX_LOCATE_DEBUG3: the NCC of each query line's series with its true match in the grid view
// nearest to the truth, and that line's best NCC over the whole view.
void debugSeries(const LocateQuery& q, const LocateDb& db, const std::vector<int>& view_room, int room,
                 const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  const Eigen::Vector3d c = truth.centreModel(level_R_model);
  std::uint32_t nearest = 0;
  double best_d = 1e9;
  std::vector<Eigen::Vector3d> centres;
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    const double* m = db.views[v].camera_T_model;
    Eigen::Matrix3d R;
    R << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
    const Eigen::Vector3d cv = -(R.transpose() * Eigen::Vector3d(m[3], m[7], m[11]));
    if (view_room[v] == room && (cv - c).norm() < best_d) {
      best_d = (cv - c).norm();
      nearest = v;
    }
  }
  const std::size_t bins2 = 2 * std::size_t(db.hash.enhanced_bins);
  std::vector<HashLine> h;
  for (const QueryLine& l : q.lines) h.push_back(hashLine(l));
  std::vector<std::uint8_t> series(h.size() * bins2);
  for (std::size_t i = 0; i < h.size(); ++i)
    enhancedSeries(db.hash, Span<const HashLine>(h), i, series.data() + i * bins2);
  const DbView& view = db.views[nearest];
  int seen = 0;
  for (std::uint32_t i = 0; i < view.line_count; ++i) {
    bool any = false;
    for (std::size_t r = 0; r < q.lines.size() && !any; ++r) {
      any = trueMatch(q.lines[r], db.lines[view.first_line + i], truth, level_R_model);
    }
    seen += any ? 1 : 0;
  }
  std::printf("room %d: nearest view %u at %.2f m, %u lines, %d of them in the query (%zu query lines)\n",
              room + 1, nearest, best_d, view.line_count, seen, q.lines.size());
  for (std::size_t r = 0; r < q.lines.size(); ++r) {
    if (h[r].length() < db.hash.min_series_length) continue;
    for (std::uint32_t i = 0; i < view.line_count; ++i) {
      if (!trueMatch(q.lines[r], db.lines[view.first_line + i], truth, level_R_model)) continue;
      const double ncc =
          normalizedCrossCorrelation(db.lineSeries(nearest, i), series.data() + r * bins2, bins2);
      double row_best = -1;
      for (std::size_t k = 0; k < q.lines.size(); ++k) {
        row_best = std::max(row_best, normalizedCrossCorrelation(db.lineSeries(nearest, i),
                                                                 series.data() + k * bins2, bins2));
      }
      // The one-sided coverage of the same pair, the best of its row (query lines) and column (view lines).
      std::vector<std::uint8_t> model(bins2), counts(bins2);
      (void)unsmoothSeries(db.lineSeries(nearest, i), db.hash.enhanced_bins, model.data());
      enhancedCounts(db.hash, Span<const HashLine>(h), r, counts.data());
      const double coverage = seriesCoverage(model.data(), counts.data(), db.hash.enhanced_bins, 0.5);
      double cov_row = 0, cov_col = 0;
      for (std::size_t k = 0; k < q.lines.size(); ++k) {
        std::vector<std::uint8_t> other(bins2);
        enhancedCounts(db.hash, Span<const HashLine>(h), k, other.data());
        if (q.lines[k].side == q.lines[r].side)
          cov_row = std::max(cov_row, seriesCoverage(model.data(), other.data(), db.hash.enhanced_bins, 0.5));
      }
      for (std::uint32_t j = 0; j < view.line_count; ++j) {
        if (db.lines[view.first_line + j].side != db.lines[view.first_line + i].side) continue;
        (void)unsmoothSeries(db.lineSeries(nearest, j), db.hash.enhanced_bins, model.data());
        cov_col = std::max(cov_col, seriesCoverage(model.data(), counts.data(), db.hash.enhanced_bins, 0.5));
      }
      std::printf(
          "  q%zu - l%u: ncc %.2f (row best %.2f), coverage %.2f (row best %.2f, column best %.2f)\n   q:", r,
          i, ncc, row_best, coverage, cov_row, cov_col);
      for (std::size_t b = 0; b < bins2; ++b) std::printf(" %d", series[r * bins2 + b]);
      std::printf("\n   l:");
      for (std::size_t b = 0; b < bins2; ++b) std::printf(" %d", db.lineSeries(nearest, i)[b]);
      std::printf("\n");
    }
  }
}

void missReason(const LocateQuery& q, const DbLine& l, const LevelPose& truth,
                const Eigen::Matrix3d& level_R_model) {
  const Eigen::Vector2d top = viewCoordinates(
      ViewKind::kPanorama,
      truth.toQuery(level_R_model, Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2])));
  const Eigen::Vector2d bot = viewCoordinates(
      ViewKind::kPanorama,
      truth.toQuery(level_R_model, Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2])));
  int same = 0, other = 0;
  for (const QueryLine& ql : q.lines) {
    const double dx =
        std::remainder(0.5 * (top.x() + bot.x()) - 0.5 * (ql.top_view.x() + ql.bottom_view.x()), kTwoPi);
    if (std::abs(dx) > 0.03) continue;
    (std::uint32_t(ql.side) == l.side ? same : other) += 1;
    std::printf("    near: side %d frame %u px [%.0f %.0f]-[%.0f %.0f] corner ends %u\n", int(ql.side), ql.frame,
                ql.top_px.x(), ql.top_px.y(), ql.bottom_px.x(), ql.bottom_px.y(), unsigned(ql.corner_ends));
  }
  std::printf("  miss side %u az %.3f el [%.2f %.2f] xy %.2f %.2f: near same side %d other %d\n", l.side,
              0.5 * (top.x() + bot.x()), top.y(), bot.y(), l.top_model[0], l.top_model[1], same, other);
}

// Line-feature recall and precision of a sweep against the model's visible vertical edges at the
// true position (a panorama view of the exact model built there): recall = those edges with a
// query line on them, precision = query lines on one of them (the rest is clutter or noise).
struct LineRecall {
  int edges = 0, found = 0, lines = 0, on_edge = 0;
  void add(const LocateQuery& q, const LocateDb& truth_db, std::uint32_t view, const LevelPose& truth,
           const Eigen::Matrix3d& level_R_model, std::vector<MissedEdge>* missed) {
    Span<const DbLine> edge_lines = truth_db.viewLines(view);
    // Per model edge: a fold between two visible faces is stored as a Left and a Right line, and
    // the image shows one of them.
    for (std::size_t i = 0; i < edge_lines.size(); ++i) {
      bool seen_before = false;
      for (std::size_t j = 0; j < i; ++j)
        seen_before = seen_before || edge_lines[j].edge == edge_lines[i].edge;
      if (seen_before) continue;
      bool any = false;
      for (std::size_t j = i; j < edge_lines.size(); ++j) {
        if (edge_lines[j].edge != edge_lines[i].edge) continue;
        for (std::size_t r = 0; r < q.lines.size() && !any; ++r)
          any = trueMatch(q.lines[r], edge_lines[j], truth, level_R_model);
      }
      ++edges;
      found += any ? 1 : 0;
      if (!any && std::getenv("MAPFIX_LOCATE_RECALL") != nullptr)
        missReason(q, edge_lines[i], truth, level_R_model);
      const DbLine& l = edge_lines[i];
      if (!any)
        missed->push_back({Eigen::Vector3d(l.top_model[0], l.top_model[1], l.top_model[2]),
                           Eigen::Vector3d(l.bottom_model[0], l.bottom_model[1], l.bottom_model[2])});
    }
    for (const QueryLine& ql : q.lines) {
      bool any = false;
      for (std::size_t i = 0; i < edge_lines.size() && !any; ++i)
        any = trueMatch(ql, edge_lines[i], truth, level_R_model);
      ++lines;
      on_edge += any ? 1 : 0;
    }
  }
  void print() const {
    std::printf(
        "rooms: sweep line features vs the visible vertical model edges at the true position: recall %d/%d "
        "(%.0f %%), precision %d/%d (%.0f %%)\n",
        found, edges, edges > 0 ? 100.0 * found / edges : 0.0, on_edge, lines,
        lines > 0 ? 100.0 * on_edge / lines : 0.0);
  }
};

// MAPFIX_LOCATE_MISSES: the sweep's frames rendered again without the clutter, for the causes.
bool diagnoseSweep(int index, const Sweep& sw, const LocateQuery& q, const io::SimScene& scene,
                   const std::vector<MissedEdge>& missed, Rasterizer* raster, MissDiagnosis* misses) {
  std::vector<io::GreyImage> clean(sw.images.size());
  std::vector<MissFrame> frames;
  for (std::size_t f = 0; f < sw.images.size(); ++f) {
    clean[f] = sw.images[f];
    const MaterialView materials{Span<const std::uint16_t>(scene.tracker_model.triangle_material),
                                 Span<const Material>(scene.materials)};
    if (!ok(raster->render(scene.tracker_model.view(), materials, sw.truth[f], scene.lighting, clean[f].view())))
      return false;
  }
  for (std::size_t f = 0; f < sw.images.size(); ++f)
    frames.push_back({sw.images[f].view(), clean[f].view(), sw.truth[f], q.frames[f].camera_R_level});
  misses->addSweep(index, frames, missed);
  return true;
}

// The most candidates a view of `room` got, and how many views (of any room) got more.
int roomBest(const std::vector<int>& per_view, const std::vector<int>& view_room, int room) {
  int best = 0;
  for (std::size_t v = 0; v < per_view.size(); ++v) {
    if (view_room[v] == room) best = std::max(best, per_view[v]);
  }
  return best;
}

// MAPFIX_LOCATE_DEBUG: the evidence of each verified view's best hypothesis (the choice among them).
void printVerified(const LocateResult& result, const std::vector<int>& view_room, int room,
                   const LevelPose& truth, const Eigen::Matrix3d& level_R_model) {
  for (const ViewEvidence& e : result.verified) {
    std::printf(
        "  verified view %u room %d%s: %u/%u (%.2f), unseen %u, tall unexplained %u; level pose %.3f m / "
        "%.2f deg off\n",
        e.view, view_room[e.view] + 1, view_room[e.view] == room ? " (true)" : "", e.inliers, e.expected,
        e.fraction(), e.unseen, e.unexplained_tall,
        (e.pose.centreModel(level_R_model) - truth.centreModel(level_R_model)).norm(),
        std::abs(std::remainder(e.pose.yaw_rad - truth.yaw_rad, kTwoPi)) / kDeg);
  }
}

int viewsAbove(const std::vector<int>& per_view, int count) {
  return int(std::count_if(per_view.begin(), per_view.end(), [count](int c) { return c > count; }));
}

// MAPFIX_LOCATE_DEBUG: a frame's rotation error and standard deviation about the model's axes
// (x, y: tilt; z, up: yaw), to tell an error all frames share (the sweep's yaw) from a frame's own.
void printRotationAxes(const Pose& estimate, const Matrix6d& covariance, const Pose& truth) {
  const Eigen::AngleAxisd aa(truth.rotation * estimate.rotation.transpose());
  const Eigen::Vector3d error = estimate.rotation.transpose() * (aa.angle() * aa.axis()) / kDeg;
  const Eigen::Matrix3d cov = estimate.rotation.transpose() * covariance.bottomRightCorner<3, 3>() * estimate.rotation;
  const Eigen::Vector3d sd = cov.diagonal().cwiseSqrt() / kDeg;
  std::printf("    model axes x y z: error %+.2f %+.2f %+.2f deg, std %.2f %.2f %.2f deg\n", error.x(), error.y(),
              error.z(), sd.x(), sd.y(), sd.z());
}

struct MethodStats {
  int queries = 0, place_ok = 0, located = 0, confident_wrong = 0, true_found = 0, true_total = 0,
      false_found = 0;
  int place_by_candidates = 0;  // the seed's criterion: the panorama with the most candidates is in the room
  int posed_frames = 0;         // of the located sweeps (all theirs, unless --unfixed-frames unposed)
  std::vector<double> pos_err, rot_err, ms;
  NeesStats nees;
  int table[kRooms][kRooms + 2] =
      {};  // per query room: true matches, correctly identified, candidates per db room
};

void printTable(const char* name, const MethodStats& s) {
  std::printf(
      "\n%s: truth table (rows: query room; gt = true matches available, ok = correctly identified, then "
      "candidate matches per database room)\n      gt   ok |",
      name);
  for (int j = 0; j < kRooms; ++j) std::printf("  R%d ", j + 1);
  std::printf("\n");
  for (int i = 0; i < kRooms; ++i) {
    std::printf("R%d  %4d %4d |", i + 1, s.table[i][0], s.table[i][1]);
    for (int j = 0; j < kRooms; ++j) std::printf(" %4d", s.table[i][2 + j]);
    std::printf("\n");
  }
  std::vector<double> p = s.pos_err, r = s.rot_err, t = s.ms;
  std::sort(p.begin(), p.end());
  std::sort(r.begin(), r.end());
  std::sort(t.begin(), t.end());
  std::printf(
      "%s: correct place %d/%d (panorama with the most candidates: %d/%d), located %d (frames with a pose %d), "
      "confident wrong %d, true "
      "matches found %d/%d (%.0f %%), false matches %d; pose error median %.3f m / %.2f deg (max %.3f m / "
      "%.2f "
      "deg); locate per sweep median %.2f ms, max %.2f ms\n",
      name, s.place_ok, s.queries, s.place_by_candidates, s.queries, s.located, s.posed_frames, s.confident_wrong,
      s.true_found, s.true_total, s.true_total > 0 ? 100.0 * s.true_found / s.true_total : 0.0, s.false_found,
      p.empty() ? 0 : p[p.size() / 2], r.empty() ? 0 : r[r.size() / 2], p.empty() ? 0 : p.back(),
      r.empty() ? 0 : r.back(), t.empty() ? 0 : t[t.size() / 2], t.empty() ? 0 : t.back());
  std::printf("%s: %s\n", name, s.nees.summary().c_str());
}

}  // namespace

int runRooms(int argc, char** argv) {
  int sweeps_per_room = 3;
  double spacing = 1.5;
  bool funnel = false, order = false, lost = false;
  // rooms --order 1: the order diagnosis (rooms_order.hpp), its settings and score (0 chain, 1 above
  // the turned-around query's, 2 per expected line).
  std::string order_settings = "0.7:0.5,2:0.5,3:1,5:0.7,5:1,10:1,5:1.5,30:1";
  int order_score = 0;
  io::LocateFramesOptions frame_options;
  for (int i = 1; i + 1 < argc; i += 2) {
    (void)parseLineOption(argv[i], argv[i + 1], &frame_options);
    if (std::string(argv[i]) == "--sweeps") sweeps_per_room = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--grid-spacing") spacing = std::atof(argv[i + 1]);
    if (std::string(argv[i]) == "--funnel") funnel = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--order") order = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--lost") lost = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--order-settings") order_settings = argv[i + 1];
    if (std::string(argv[i]) == "--order-score") order_score = std::atoi(argv[i + 1]);
  }
  std::mt19937_64 rng(2026);
  io::SimScene scene;
  scene.name = "rooms";
  scene.up = UpAxis::kPosZ;
  const std::uint16_t m[6] = {scene.addMaterial(190),
                              scene.addMaterial(120, TextureKind::kTiles, 0.5, 25),
                              scene.addMaterial(230),
                              scene.addMaterial(140),
                              scene.addMaterial(90, TextureKind::kNoise, 0.2, 30),
                              scene.addMaterial(60, TextureKind::kStripes, 0.05, 40)};
  std::vector<Room> rooms;
  for (int k = 0; k < kRooms; ++k) rooms.push_back(addRoom(&scene, k, &rng, m));
  scene.rendered = scene.tracker_model;
  for (const Room& r : rooms) addClutter(&scene, r, &rng, m[4], m[5]);
  scene.lighting.to_light_model = Eigen::Vector3d(0.3, -0.5, 0.8);
  // The map as surveyed: blocks off by 3 cm, vertices by 1 cm more.
  const io::SceneData map = sceneData(io::perturbMesh(scene.tracker_model, 0.03, 0.01, 5), "rooms");
  io::LocateDbBuildOptions o;
  o.up = UpAxis::kPosZ;
  o.intrinsics = evalIntrinsics();
  o.facade = false;
  o.grid = true;
  std::vector<int> view_room;
  for (int k = 0; k < kRooms; ++k) {
    const Room& r = rooms[std::size_t(k)];
    // The seed's "equally spaced grid" (7.3.2) at `spacing` m, centred in the room, 0.5 m from the walls.
    const Eigen::Vector3d extent = r.hi - r.lo;
    const int nx = std::max(1, int((extent.x() - 1.0) / spacing) + 1),
              ny = std::max(1, int((extent.y() - 1.0) / spacing) + 1);
    const double x0 = r.lo.x() + 0.5 * (extent.x() - (nx - 1) * spacing),
                 y0 = r.lo.y() + 0.5 * (extent.y() - (ny - 1) * spacing);
    for (int ix = 0; ix < nx; ++ix) {
      for (int iy = 0; iy < ny; ++iy) {
        const Eigen::Vector3d p(x0 + ix * spacing, y0 + iy * spacing, 1.5);
        if (insidePillar(r, p, 0.3)) continue;
        o.grid_positions.push_back(p);
        view_room.push_back(k);
      }
    }
  }
  o.min_view_lines = 3;
  io::LocateDbData data;
  std::string error;
  const auto b0 = std::chrono::steady_clock::now();
  if (!io::buildLocateDb(map, o, &data, &error)) {
    std::fprintf(stderr, "rooms: %s\n", error.c_str());
    return 1;
  }
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
  const std::vector<std::uint8_t> bytes = io::serializeLocateDb(data);
  std::printf(
      "rooms: database %zu panoramas, %zu lines, %zu bases, %zu entries, %zu bytes (%.2f s to build)\n",
      data.views.size(), data.lines.size(), data.bases.size(), data.entries.size(), bytes.size(), build_s);
  if (data.views.size() != o.grid_positions.size()) {
    std::printf("rooms: some grid views were dropped; room attribution would be wrong\n");
    return 1;
  }
  io::LoadedLocateDb db;
  if (!io::bindLocateDbBytes(bytes, &db, &error)) return 1;
  // Render the sweeps.
  RasterConfig rc;
  rc.intrinsics = o.intrinsics;
  rc.supersample = 2;
  std::vector<unsigned char> raster_memory(Rasterizer::arenaBytes(rc));
  Arena raster_arena(raster_memory.data(), raster_memory.size());
  Rasterizer raster;
  if (!ok(raster.init(rc, raster_arena))) return 1;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Sweep> sweeps;
  for (int k = 0; k < kRooms; ++k) {
    const Room& r = rooms[std::size_t(k)];
    for (int s = 0; s < sweeps_per_room; ++s) {
      Eigen::Vector3d c;
      do {
        c = Eigen::Vector3d(r.lo.x() + 1.0 + (r.hi.x() - r.lo.x() - 2.0) * u(rng),
                            r.lo.y() + 1.0 + (r.hi.y() - r.lo.y() - 2.0) * u(rng), 1.4 + 0.2 * u(rng));
      } while (insidePillar(r, c, 0.5));
      Sweep sw;
      sw.room = k;
      const double yaw0 = kTwoPi * u(rng), offset = kTwoPi * u(rng);
      for (int f = 0; f < 8; ++f) {
        const RollPitchYaw truth_rpy{2.0 * kDeg * n(rng), 4.0 * kDeg * n(rng),
                                     yaw0 + f * 45.0 * kDeg + 2.0 * kDeg * n(rng)};
        const Eigen::Matrix3d R = cameraRModel(truth_rpy, UpAxis::kPosZ);
        sw.truth.push_back(Pose(R, -(R * c)));
        sw.ahrs.push_back(RollPitchYaw{truth_rpy.roll_rad + kDeg * n(rng),
                                       truth_rpy.pitch_rad + kDeg * n(rng),
                                       truth_rpy.yaw_rad + offset + 0.3 * kDeg * n(rng)});
        io::GreyImage image;
        image.width = 640;
        image.height = 480;
        image.pixels.assign(640 * 480, 0);
        if (!ok(raster.render(scene.rendered.view(), scene.materialView(), sw.truth.back(), scene.lighting,
                              image.view())))
          return 1;
        if (std::getenv("MAPFIX_LOCATE_DUMP") !=
            nullptr) {  // frames for a look: /tmp/rooms_<room>_<sweep>_<frame>.png
          io::Image png;
          png.width = 640;
          png.height = 480;
          png.channels = 1;
          png.maxval = 255;
          png.samples.assign(image.pixels.begin(), image.pixels.end());
          std::string ignored;
          (void)io::writeImage(
              "/tmp/rooms_" + std::to_string(k) + "_" + std::to_string(s) + "_" + std::to_string(f) + ".png",
              png, &ignored);
        }
        sw.images.push_back(std::move(image));
      }
      sweeps.push_back(std::move(sw));
    }
  }
  // The exact model's visible vertical edges at each sweep's true position (for the recall).
  io::LocateDbBuildOptions truth_options = o;
  truth_options.grid_positions.clear();
  for (const Sweep& sw : sweeps)
    truth_options.grid_positions.push_back(-(sw.truth[0].rotation.transpose() * sw.truth[0].translation));
  truth_options.min_view_lines = 0;
  io::LocateDbData truth_data;
  io::LoadedLocateDb truth_db;
  if (!io::buildLocateDb(sceneData(scene.tracker_model, "rooms"), truth_options, &truth_data, &error) ||
      truth_data.views.size() != sweeps.size() ||
      !io::bindLocateDbBytes(io::serializeLocateDb(truth_data), &truth_db, &error)) {
    std::fprintf(stderr, "rooms: truth views: %s\n", error.c_str());
    return 1;
  }
  LineRecall recall;
  const bool diagnose_misses = std::getenv("MAPFIX_LOCATE_MISSES") != nullptr;
  MissDiagnosis misses;
  if (diagnose_misses && !misses.init(frame_options, o.intrinsics)) return 1;
  io::FrameLocator locator;
  // The debug output prints each verified view's free-space counts (one more pass per view).
  frame_options.localizer.view_free_space = std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr;
  if (!locator.init(db.db, o.intrinsics, frame_options, &error)) {
    std::fprintf(stderr, "rooms: %s\n", error.c_str());
    return 1;
  }
  std::printf("rooms: verification radius for sweeps %.2f m\n",
              locator.localizer().verifyRadius(ViewKind::kPanorama));
  const Eigen::Matrix3d level_R_model = levelRModel(UpAxis::kPosZ);
  MethodStats stats[2];
  std::vector<double> features_ms;  // the query lines of a sweep's 8 frames
  MatchFunnel funnels[2];
  LostDiagnosis lost_diagnosis;  // rooms --lost 1: where the enhanced sweeps lose the true room
  OrderDiagnosis order_diagnosis(order_settings, OrderScore(std::min(2, std::max(0, order_score))));
  const char* names[2] = {"conventional", "enhanced"};
  for (std::size_t sweep_index = 0; sweep_index < sweeps.size(); ++sweep_index) {
    const Sweep& sw = sweeps[sweep_index];
    std::vector<ConstImageU8> views;
    for (const io::GreyImage& g : sw.images) views.push_back(g.view());
    for (int method = 0; method < 2; ++method) {
      io::LocateOutcome out;
      if (!locator.locate(views, sw.ahrs, method == 0 ? LocateMethod::kConventional : LocateMethod::kEnhanced,
                          &out, &error)) {
        std::fprintf(stderr, "rooms: %s\n", error.c_str());
        return 1;
      }
      traceOutcome(method == 0 ? "rooms-conv" : "rooms-enh", int(sweep_index), out);
      const LocateQuery& q = locator.query();
      const LevelPose truth = truthLevelPose(sw.truth[0], level_R_model, q.frames[0].camera_R_level);
      if (method == 0) {
        std::vector<MissedEdge> missed;
        recall.add(q, truth_db.db, std::uint32_t(sweep_index), truth, level_R_model, &missed);
        if (diagnose_misses && !diagnoseSweep(int(sweep_index), sw, q, scene, missed, &raster, &misses)) return 1;
      }
      MethodStats& s = stats[method];
      if (funnel)
        funnels[method].add(q, db.db, locator.localizer().config(),
                            method == 0 ? LocateMethod::kConventional : LocateMethod::kEnhanced, out.result,
                            view_room, sw.room, truth, level_R_model);
      if (lost && method == 1)
        lost_diagnosis.add(int(sweep_index), q, db.db, locator.localizer().config(), out.result, view_room,
                           sw.room, truth, level_R_model);
      if (order)
        order_diagnosis.add(method, int(sweep_index), q, db.db, out.result,
                            locator.localizer().verifyRadius(ViewKind::kPanorama), view_room, sw.room, truth,
                            level_R_model);
      ++s.queries;
      s.ms.push_back(out.locate_ms);
      if (method == 0) features_ms.push_back(out.features_ms);
      // True matches available: query lines with a consistent line in some view of the true room.
      int available = 0;
      for (std::size_t r = 0; r < q.lines.size(); ++r) {
        bool any = false;
        for (std::size_t v = 0; v < db.db.views.size() && !any; ++v) {
          if (view_room[v] != sw.room) continue;
          for (const DbLine& l : db.db.viewLines(std::uint32_t(v)))
            any = any || trueMatch(q.lines[r], l, truth, level_R_model);
        }
        available += any ? 1 : 0;
      }
      std::vector<std::uint32_t> correct_queries;
      std::vector<int> per_view(db.db.views.size(), 0);
      int false_count = 0;
      // With --guided-matches 1 the table counts the matches under the verified hypothesis instead
      // of the hashing's candidates.
      const bool guided = frame_options.localizer.guided_matches;
      for (const LineCorrespondence& c : guided ? out.result.guided_matches : out.result.candidates) {
        const std::uint32_t view = db.db.viewOfLine(c.line);
        ++per_view[view];
        const int room = view_room[view];
        ++s.table[sw.room][2 + room];
        const bool is_true =
            room == sw.room && trueMatch(q.lines[c.query], db.db.lines[c.line], truth, level_R_model);
        if (is_true &&
            std::find(correct_queries.begin(), correct_queries.end(), c.query) == correct_queries.end())
          correct_queries.push_back(c.query);
        false_count += is_true ? 0 : 1;
      }
      const auto most = std::max_element(per_view.begin(), per_view.end());
      if (*most > 0 && view_room[std::size_t(most - per_view.begin())] == sw.room) ++s.place_by_candidates;
      if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr) {
        std::printf(
            "%s room %d: query lines %zu, available %d, candidates %zu (most in a view of the room: %d, "
            "views with more: %d), hypotheses %u, best view %u (room %d) "
            "inliers %u/%u runner %u: %s; level pose %.3f m / %.2f deg off\n",
            names[method], sw.room + 1, q.lines.size(), available, out.result.candidates.size(),
            roomBest(per_view, view_room, sw.room), viewsAbove(per_view, roomBest(per_view, view_room, sw.room)),
            out.result.hypotheses, out.result.view, view_room[out.result.view] + 1, out.result.inliers,
            out.result.expected, out.result.runner_up, out.result.reason,
            (out.result.level_pose.centreModel(level_R_model) - truth.centreModel(level_R_model)).norm(),
            std::abs(std::remainder(out.result.level_pose.yaw_rad - truth.yaw_rad, kTwoPi)) / kDeg);
      }
      if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr)
        printVerified(out.result, view_room, sw.room, truth, level_R_model);
      if (std::getenv("MAPFIX_LOCATE_DEBUG3") != nullptr && method == 0) {
        debugSeries(q, db.db, view_room, sw.room, truth, level_R_model);
      }
      if (std::getenv("MAPFIX_LOCATE_DEBUG2") != nullptr && method == 0)
        debugLines(q, db.db, view_room, sw.room, truth, level_R_model);
      s.table[sw.room][0] += available;
      s.table[sw.room][1] += int(correct_queries.size());
      s.true_total += available;
      s.true_found += int(correct_queries.size());
      s.false_found += false_count;
      const bool has_view = out.result.hypotheses > 0 && out.result.inliers > 0;
      if (has_view && view_room[out.result.view] == sw.room) ++s.place_ok;
      if (ok(out.result.status)) {
        ++s.located;
        double worst_pos = 0, worst_rot = 0;
        for (std::size_t f = 0; f < sw.truth.size(); ++f) {
          if (!out.result.framePosed(f)) continue;  // --unfixed-frames unposed: that frame has no pose
          s.posed_frames += 1;
          worst_pos = std::max(worst_pos, positionError(out.frame_poses[f], sw.truth[f]));
          worst_rot = std::max(worst_rot, rotationErrorRad(out.frame_poses[f], sw.truth[f]) / kDeg);
        }
        s.pos_err.push_back(worst_pos);
        s.rot_err.push_back(worst_rot);
        s.nees.add(out, sw.truth, locator.localizer().sweepControlPoints());
        if (worst_pos > 0.05 || worst_rot > 2.0) ++s.confident_wrong;
        if (std::getenv("MAPFIX_LOCATE_DEBUG") != nullptr) {
          std::printf("%s room %d located: worst frame %.3f m / %.2f deg off; reference frame %u %.3f m / %.2f deg\n",
                      names[method], sw.room + 1, worst_pos, worst_rot, out.result.reference_frame,
                      positionError(out.frame_poses[out.result.reference_frame], sw.truth[out.result.reference_frame]),
                      rotationErrorRad(out.frame_poses[out.result.reference_frame],
                                       sw.truth[out.result.reference_frame]) / kDeg);
          for (std::size_t f = 0; f < out.result.frame_covariances.size(); ++f) {
            const PoseStdDev sd = poseStdDev(out.frame_poses[f], out.result.frame_covariances[f]);
            std::printf("  frame %zu%s: %.3f m / %.2f deg off, std %.3f m / %.2f deg\n", f,
                        out.result.framePosed(f) ? "" : " (no pose)",
                        positionError(out.frame_poses[f], sw.truth[f]),
                        rotationErrorRad(out.frame_poses[f], sw.truth[f]) / kDeg, sd.position_3d_m,
                        sd.rotation_camera_rad.norm() / kDeg);
            printRotationAxes(out.frame_poses[f], out.result.frame_covariances[f], sw.truth[f]);
          }
        }
      }
    }
  }
  recall.print();
  std::sort(features_ms.begin(), features_ms.end());
  std::printf("rooms: query lines per sweep (8 frames) median %.1f ms, max %.1f ms\n",
              features_ms[features_ms.size() / 2], features_ms.back());
  if (diagnose_misses) misses.print();
  if (frame_options.localizer.guided_matches)
    std::printf("\nrooms: --guided-matches 1: the tables count the guided matches, not the candidates\n");
  for (int method = 0; method < 2; ++method) printTable(names[method], stats[method]);
  for (int method = 0; funnel && method < 2; ++method) funnels[method].print(names[method]);
  if (order) order_diagnosis.print();
  if (lost) lost_diagnosis.print();
  return 0;
}

}  // namespace mapfix::locate_eval
