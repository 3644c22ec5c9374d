#include "rooms_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "eval.hpp"
#include "mapfix/locate/hashing.hpp"

namespace mapfix::locate_eval {

namespace {

constexpr double kPiD = 3.14159265358979323846;

double wrap(double a) { return std::remainder(a, kTwoPi); }

// Azimuth measured from `cut`, in [0, 2 pi).
double from(double az, double cut) {
  const double d = std::fmod(az - cut, kTwoPi);
  return d < 0 ? d + kTwoPi : d;
}

// The middle of the widest empty arc between the model azimuths: where a cyclic chain is least
// likely to be cut.
double widestGapCut(std::vector<double> az) {
  if (az.empty()) return 0.0;
  for (double& a : az) a = from(a, 0.0);
  std::sort(az.begin(), az.end());
  double best = az.front() + kTwoPi - az.back(), cut = az.back() + 0.5 * best;
  for (std::size_t i = 1; i < az.size(); ++i) {
    if (az[i] - az[i - 1] > best) best = az[i] - az[i - 1], cut = 0.5 * (az[i] + az[i - 1]);
  }
  return cut;
}

struct Pair {
  double m, q;  // azimuths from the cut (the query's unrolled next to its model line's)
  int side;     // an edge seen as both classes gives two lines at one azimuth: the class orders them
};

// (azimuth, class) of b after a's, on both sides.
bool after(const Pair& a, const Pair& b) {
  return (b.m > a.m || (b.m == a.m && b.side > a.side)) && (b.q > a.q || (b.q == a.q && b.side > a.side));
}

}  // namespace

int orderChain(const std::vector<double>& model_az, const std::vector<int>& model_side,
               const std::vector<double>& query_az, const std::vector<int>& query_side,
               OrderSetting setting) {
  const double cut = widestGapCut(model_az);
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < model_az.size(); ++i) {
    for (std::size_t j = 0; j < query_az.size(); ++j) {
      const double d = wrap(query_az[j] - model_az[i]);
      if (model_side[i] != query_side[j] || std::abs(d) >= setting.window_rad) continue;
      const double m = from(model_az[i], cut);
      pairs.push_back(Pair{m, m + d, model_side[i]});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.m != b.m ? a.m < b.m : (a.side != b.side ? a.side < b.side : a.q < b.q);
  });
  std::vector<int> chain(pairs.size(), 1);
  int longest = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j) {
      const double gm = pairs[k].m - pairs[j].m, gq = pairs[k].q - pairs[j].q;
      if (after(pairs[j], pairs[k]) && std::abs(gm - gq) < setting.gap_rad)
        chain[k] = std::max(chain[k], chain[j] + 1);
    }
    longest = std::max(longest, chain[k]);
  }
  return longest;
}

OrderDiagnosis::OrderDiagnosis(const std::string& grid, OrderScore kind) : score(kind) {
  const double deg = kPiD / 180.0;
  for (const char* p = grid.c_str(); *p != 0;) {  // "window:gap,window:gap,..." in degrees
    char* end = nullptr;
    const double w = std::strtod(p, &end);
    if (end == p || *end != ':') break;
    const double g = std::strtod(end + 1, &end);
    settings.push_back({w * deg, g * deg});
    p = *end == ',' ? end + 1 : end;
  }
  for (Tally& t : tally) t.order_right = t.won = t.lost = std::vector<int>(settings.size(), 0);
}

namespace {

// The model lines a verified view's hypothesis is checked against (the Localizer's
// forEachNearbyLine: its view's, then those of the views within the verification radius, each edge
// side once, in front), as azimuths and classes in the query's level frame.
void modelAzimuths(const LocateDb& db, std::uint32_t view, const LevelPose& pose, double radius_m,
                   const Eigen::Matrix3d& level_R_model, std::vector<double>* az, std::vector<int>* side) {
  std::vector<char> seen;
  const Eigen::Vector3d centre = pose.centreModel(level_R_model);
  for (std::uint32_t k = 0; k < db.views.size(); ++k) {
    const std::uint32_t w = k == 0 ? view : (k == view ? 0 : k);
    const double* T = db.views[w].camera_T_model;
    const Eigen::Matrix3d R =
        (Eigen::Matrix3d() << T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]).finished();
    const Eigen::Vector3d c = -(R.transpose() * Eigen::Vector3d(T[3], T[7], T[11]));
    if (w != view && !(radius_m > 0 && (c - centre).norm() < radius_m)) continue;
    for (const DbLine& ml : db.viewLines(w)) {
      const std::size_t key = std::size_t(ml.edge) * 2 + (ml.side & 1u);
      if (seen.size() <= key) seen.resize(key + 1, 0);
      if (seen[key]) continue;
      seen[key] = 1;
      const Eigen::Vector3d top =
          pose.toQuery(level_R_model, Eigen::Vector3d(ml.top_model[0], ml.top_model[1], ml.top_model[2]));
      const Eigen::Vector3d bottom = pose.toQuery(
          level_R_model, Eigen::Vector3d(ml.bottom_model[0], ml.bottom_model[1], ml.bottom_model[2]));
      if (!inFront(ViewKind::kPanorama, top) || !inFront(ViewKind::kPanorama, bottom)) continue;
      const double a = viewCoordinates(ViewKind::kPanorama, top).x(),
                   b = viewCoordinates(ViewKind::kPanorama, bottom).x();
      az->push_back(a + 0.5 * wrap(b - a));
      side->push_back(int(ml.side));
    }
  }
}

}  // namespace

void OrderDiagnosis::add(int method, int sweep, const LocateQuery& query, const LocateDb& db,
                         const LocateResult& result, double verify_radius_m,
                         const std::vector<int>& view_room, int room, const LevelPose& truth,
                         const Eigen::Matrix3d& level_R_model) {
  Tally& t = tally[method];
  ++t.sweeps;
  std::vector<double> query_az;
  std::vector<int> query_side;
  for (const QueryLine& l : query.lines) {
    query_az.push_back(hashLine(l).mid().x());
    query_side.push_back(int(l.side));
  }
  // The query turned around (OrderScore::kAboveChance): azimuth a read as -a, the same density of
  // lines and no true order.
  std::vector<double> mirrored(query_az.size());
  const bool has_view = result.hypotheses > 0 && result.inliers > 0;
  const bool count_right = has_view && view_room[result.view] == room;
  t.count_right += count_right ? 1 : 0;
  // Per verified view: its order scores; the best score's view per setting (ties: more inliers).
  const std::size_t ns = settings.size();
  std::vector<double> best(ns, -1e9);
  std::vector<int> best_inliers(ns, -1);
  std::vector<int> best_room(ns, -1);
  int true_rank = 0, rank_of_true = -1;
  std::vector<const ViewEvidence*> by_count;
  for (const ViewEvidence& e : result.verified) by_count.push_back(&e);
  std::stable_sort(by_count.begin(), by_count.end(),
                   [](const ViewEvidence* a, const ViewEvidence* b) { return a->inliers > b->inliers; });
  for (const ViewEvidence* e : by_count) {
    ++true_rank;
    if (rank_of_true < 0 && view_room[e->view] == room) rank_of_true = true_rank;
  }
  std::string views;
  for (const ViewEvidence* e : by_count) {
    std::vector<double> model_az;
    std::vector<int> model_side;
    modelAzimuths(db, e->view, e->pose, verify_radius_m, level_R_model, &model_az, &model_side);
    for (std::size_t j = 0; j < query_az.size(); ++j) mirrored[j] = wrap(-query_az[j]);
    const double off_m = (e->pose.centreModel(level_R_model) - truth.centreModel(level_R_model)).norm();
    const double off_deg = std::abs(wrap(e->pose.yaw_rad - truth.yaw_rad)) * 180.0 / kPiD;
    char head[96];
    std::snprintf(head, sizeof head, "%s%d:%u/%u(%.1fm,%.0fd):", view_room[e->view] == room ? "**" : "",
                  view_room[e->view] + 1, e->inliers, e->expected, off_m, off_deg);
    views += head;
    for (std::size_t s = 0; s < ns; ++s) {
      double chain = orderChain(model_az, model_side, query_az, query_side, settings[s]);
      if (score == OrderScore::kAboveChance)
        chain -= orderChain(model_az, model_side, mirrored, query_side, settings[s]);
      if (score == OrderScore::kPerExpected) chain /= std::max<double>(1.0, e->expected);
      char num[24];
      std::snprintf(num, sizeof num, score == OrderScore::kPerExpected ? "%s%.2f" : "%s%.0f",
                    s == 0 ? "" : ",", chain);
      views += num;
      if (chain > best[s] || (chain == best[s] && int(e->inliers) > best_inliers[s])) {
        best[s] = chain;
        best_inliers[s] = int(e->inliers);
        best_room[s] = view_room[e->view];
      }
    }
    views += view_room[e->view] == room ? "** " : " ";
  }
  // Idea (b): the true room's best view among all views by candidates, and by candidates per line.
  std::vector<int> per_view(db.views.size(), 0);
  for (const LineCorrespondence& c : result.candidates) ++per_view[db.viewOfLine(c.line)];
  int rank_count = -1, rank_share = -1, eligible = 0;
  for (std::uint32_t v = 0; v < db.views.size(); ++v) {
    if (view_room[v] != room || per_view[v] < 2) continue;
    int above_count = 0, above_share = 0;
    const double share = double(per_view[v]) / db.views[v].line_count;
    for (std::uint32_t w = 0; w < db.views.size(); ++w) {
      above_count += per_view[w] > per_view[v] ? 1 : 0;
      above_share += per_view[w] >= 2 && double(per_view[w]) / db.views[w].line_count > share ? 1 : 0;
    }
    rank_count = rank_count < 0 ? above_count + 1 : std::min(rank_count, above_count + 1);
    rank_share = rank_share < 0 ? above_share + 1 : std::min(rank_share, above_share + 1);
  }
  for (std::uint32_t w = 0; w < db.views.size(); ++w) eligible += per_view[w] >= 2 ? 1 : 0;
  char row[200];
  std::snprintf(row, sizeof row, "| %d | %s | %d | %s | %s | %d / %d of %d |", sweep,
                method == 0 ? "conv" : "enh", room + 1, count_right ? "right" : "wrong",
                rank_of_true < 0 ? "-" : std::to_string(rank_of_true).c_str(), rank_count, rank_share,
                eligible);
  table += row;
  for (std::size_t s = 0; s < ns; ++s) {
    const bool order_right = best_room[s] == room;
    t.order_right[s] += order_right ? 1 : 0;
    t.won[s] += (!count_right && order_right) ? 1 : 0;
    t.lost[s] += (count_right && !order_right) ? 1 : 0;
    table += order_right ? " R" : " w";
  }
  table += " | " + views + "|\n";
}

void OrderDiagnosis::print() const {
  std::printf(
      "\nrooms order diagnosis: | sweep | method | room | count's choice | true room's rank | true room's "
      "best view before RANSAC, rank by candidates / by candidates per line, of views with 2+ | order's "
      "choice per setting | verified views by count: room:inliers/expected(pose off):scores (** true room) "
      "|\n%s",
      table.c_str());
  const char* names[2] = {"conventional", "enhanced"};
  for (int m = 0; m < 2; ++m) {
    const Tally& t = tally[m];
    std::printf("%s: count's place %d/%d\n", names[m], t.count_right, t.sweeps);
    for (std::size_t s = 0; s < settings.size(); ++s)
      std::printf("  order window %.1f deg gap %.1f deg: place %d/%d (won %d, lost %d against the count)\n",
                  settings[s].window_rad * 180.0 / kPiD, settings[s].gap_rad * 180.0 / kPiD, t.order_right[s],
                  t.sweeps, t.won[s], t.lost[s]);
  }
}

}  // namespace mapfix::locate_eval
