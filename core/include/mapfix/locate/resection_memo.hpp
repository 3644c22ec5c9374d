#pragma once
// One P2P resection remembered with its exact input, the control points and the starting pose:
// the rival checks (LocalizerConfig::rival_rms_ratio, edge_check_ratio) resect the best
// hypothesis and finishSingle would solve the same problem again. Found only for the same input,
// compared value by value: the same count of other points is another problem (session 12 tidy,
// the key was the count alone).
#include <cstddef>

#include "mapfix/base/span.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/resection/p2p.hpp"
#include "mapfix/resection/types.hpp"

namespace mapfix {

class ResectionMemo {
 public:
  // Storage for the remembered points, from the caller's arena (nothing is allocated here); empty:
  // nothing is ever remembered.
  void bind(Span<PointObservation> storage) {
    storage_ = storage;
    clear();
  }
  void clear() { count_ = 0, stored_ = false; }

  // Remembers `result` as the resection of `points` from `initial`; more points than the storage
  // holds are not remembered (find() then finds nothing).
  void store(Span<const PointObservation> points, const Pose& initial, const ResectionResult& result) {
    stored_ = points.size() <= storage_.size();
    if (!stored_) return;
    for (std::size_t i = 0; i < points.size(); ++i) storage_[i] = points[i];
    count_ = points.size();
    initial_ = initial;
    result_ = result;
  }

  // The remembered resection when `points` and `initial` are its input, else nullptr.
  const ResectionResult* find(Span<const PointObservation> points, const Pose& initial) const {
    if (!stored_ || points.size() != count_ || !samePose(initial, initial_)) return nullptr;
    for (std::size_t i = 0; i < count_; ++i)
      if (!samePoint(points[i], storage_[i])) return nullptr;
    return &result_;
  }

 private:
  static bool samePoint(const PointObservation& a, const PointObservation& b) {
    return a.p_model == b.p_model && a.uv_px == b.uv_px && a.sigma_px == b.sigma_px;
  }

  Span<PointObservation> storage_;
  std::size_t count_ = 0;
  bool stored_ = false;
  Pose initial_;
  ResectionResult result_;
};

}  // namespace mapfix
