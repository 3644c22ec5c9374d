#pragma once
// The rooms eval's order diagnostic (`rooms --order 1`, docs/LOCALIZATION.md section 7, "Rooms",
// "Session 11 (order)"): for each verified view, how long a chain of its model lines the sweep's
// lines follow in the same cyclic azimuth order with the same gaps, and whether that score would
// choose the right room where the count does not.
#include <string>
#include <vector>

#include "mapfix/locate/localizer.hpp"

namespace mapfix::locate_eval {

// One order score's settings: pairs of the same class within `window_rad` in azimuth under the
// view's hypothesis, chained when consecutive gaps agree within `gap_rad`.
struct OrderSetting {
  double window_rad;
  double gap_rad;
};

// The chain as is, less the chain of the query turned around (azimuth a read as -a: the same
// density of lines, no true order), or per expected line of the view.
enum class OrderScore { kChain, kAboveChance, kPerExpected };

struct OrderDiagnosis {
  std::vector<OrderSetting> settings;
  OrderScore score;
  // Per method: sweeps, the count's right places, and per setting the order score's right places,
  // where the count is wrong and the order right, and where the count is right and the order wrong.
  struct Tally {
    int sweeps = 0, count_right = 0;
    std::vector<int> order_right, won, lost;
  };
  Tally tally[2];
  std::string table;  // a markdown row per sweep
  // grid: "window:gap,..." in degrees (eval --order-settings).
  OrderDiagnosis(const std::string& grid, OrderScore kind);
  void add(int method, int sweep, const LocateQuery& query, const LocateDb& db, const LocateResult& result,
           double verify_radius_m, const std::vector<int>& view_room, int room, const LevelPose& truth,
           const Eigen::Matrix3d& level_R_model);
  void print() const;
};

// The longest chain of (model, query) line pairs, same class, within window_rad of each other in
// azimuth, each line once, in increasing azimuth on both sides (the circle cut at the model lines'
// widest gap), consecutive pairs' gaps agreeing within gap_rad. Azimuths in radians.
int orderChain(const std::vector<double>& model_az, const std::vector<int>& model_side,
               const std::vector<double>& query_az, const std::vector<int>& query_side, OrderSetting setting);

}  // namespace mapfix::locate_eval
