#include "mapfix/track/edge_polarity.hpp"

#include <algorithm>
#include <cmath>

namespace mapfix {

std::int8_t segmentPolarity(ConstImageU8 image, const Segment2& s, const EdgePolarityConfig& config) {
  const Eigen::Vector2d d = s.b - s.a;
  const double length = d.norm();
  if (length <= 0.0 || config.samples <= 0) return 0;
  const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()) * (config.offset_px / length);
  const auto grey = [&](const Eigen::Vector2d& p, int* out) {
    const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) return false;
    *out = image.at(x, y);
    return true;
  };
  int sum = 0, count = 0;
  for (int i = 0; i < config.samples; ++i) {
    const Eigen::Vector2d p = s.a + d * ((i + 0.5) / config.samples);
    int left = 0, right = 0;
    if (!grey(p + n, &left) || !grey(p - n, &right)) continue;
    sum += left - right;
    ++count;
  }
  if (2 * count < config.samples) return 0;
  const double mean = double(sum) / count;
  if (std::abs(mean) < config.min_contrast) return 0;
  return mean > 0 ? 1 : -1;
}

Status EdgePolarityMemory::init(std::size_t edges, const EdgePolarityConfig& config, Arena& arena) {
  config_ = config;
  if (config.known_after < 1 || config.known_after > 60) return Status::kInvalidArgument;
  score_ = arena.allocate<std::int8_t>(std::min(edges, config.max_edges));
  return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
}

void EdgePolarityMemory::reset() { std::fill(score_.begin(), score_.end(), std::int8_t(0)); }

std::int8_t EdgePolarityMemory::known(std::uint32_t edge) const {
  if (edge >= score_.size()) return 0;
  const int s = score_[edge];
  return s >= config_.known_after ? 1 : (s <= -config_.known_after ? -1 : 0);
}

void EdgePolarityMemory::learn(std::uint32_t edge, std::int8_t observed) {
  if (edge >= score_.size() || observed == 0) return;
  const int limit = 2 * config_.known_after;
  score_[edge] = std::int8_t(std::clamp(score_[edge] + (observed > 0 ? 1 : -1), -limit, limit));
}

}  // namespace mapfix
