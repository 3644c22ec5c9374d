#include "mapfix/track/tracker_config.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace mapfix {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

template <ConfigValueKind K>
struct KindType;
template <> struct KindType<ConfigValueKind::kReal> { using type = double; };
template <> struct KindType<ConfigValueKind::kInteger> { using type = int; };
template <> struct KindType<ConfigValueKind::kSize> { using type = std::size_t; };
template <> struct KindType<ConfigValueKind::kU32> { using type = std::uint32_t; };
template <> struct KindType<ConfigValueKind::kBool> { using type = bool; };
template <> struct KindType<ConfigValueKind::kLoss> { using type = RobustLoss; };

// One table row (tracker_config_keys.def); the static_assert keeps each key's kind true to its field's C++ type.
#define MAPFIX_KEY(NAME, KIND, SCALE, LO, HI, MEMBER, HELP)                                              \
  TrackerConfigKey {                                                                                      \
    NAME, ConfigValueKind::KIND, SCALE, LO, HI, HELP, [](TrackerConfig& c) -> void* {                    \
      static_assert(std::is_same<std::decay_t<decltype(c.MEMBER)>,                                        \
                                 KindType<ConfigValueKind::KIND>::type>::value, "key kind / field type"); \
      return &c.MEMBER;                                                                                   \
    }                                                                                                     \
  },

const TrackerConfigKey kKeys[] = {
#include "tracker_config_keys.def"
};

#undef MAPFIX_KEY

bool isWhole(double v) { return std::floor(v) == v; }

}  // namespace

Span<const TrackerConfigKey> trackerConfigKeys() { return Span<const TrackerConfigKey>(kKeys); }

const TrackerConfigKey* findTrackerConfigKey(const char* name) {
  for (const TrackerConfigKey& k : kKeys) {
    if (std::strcmp(k.name, name) == 0) return &k;
  }
  return nullptr;
}

// scale 0 marks an angle stored as its sine (segments.merge_angle_deg).
Status setTrackerConfigValue(TrackerConfig* config, const TrackerConfigKey& key, double value) {
  if (!std::isfinite(value) || value < key.min || value > key.max) return Status::kInvalidArgument;
  if (key.kind != ConfigValueKind::kReal && !isWhole(value)) return Status::kInvalidArgument;
  void* field = key.field(*config);
  switch (key.kind) {
    case ConfigValueKind::kReal:
      *static_cast<double*>(field) = key.scale == 0 ? std::sin(value * kDeg) : value * key.scale;
      break;
    case ConfigValueKind::kInteger: *static_cast<int*>(field) = int(value); break;
    case ConfigValueKind::kSize: *static_cast<std::size_t*>(field) = std::size_t(value); break;
    case ConfigValueKind::kU32: *static_cast<std::uint32_t*>(field) = std::uint32_t(value); break;
    case ConfigValueKind::kBool: *static_cast<bool*>(field) = value != 0; break;
    case ConfigValueKind::kLoss: *static_cast<RobustLoss*>(field) = RobustLoss(int(value)); break;
  }
  return Status::kOk;
}

double trackerConfigValue(const TrackerConfig& config, const TrackerConfigKey& key) {
  TrackerConfig copy = config;  // the table's accessors take a mutable config
  const void* field = key.field(copy);
  switch (key.kind) {
    case ConfigValueKind::kReal: {
      const double v = *static_cast<const double*>(field);
      return key.scale == 0 ? std::asin(v) / kDeg : v / key.scale;
    }
    case ConfigValueKind::kInteger: return *static_cast<const int*>(field);
    case ConfigValueKind::kSize: return double(*static_cast<const std::size_t*>(field));
    case ConfigValueKind::kU32: return *static_cast<const std::uint32_t*>(field);
    case ConfigValueKind::kBool: return *static_cast<const bool*>(field) ? 1 : 0;
    case ConfigValueKind::kLoss: return int(*static_cast<const RobustLoss*>(field));
  }
  return 0;
}

Status validateTrackerConfig(const TrackerConfig& c, const char** which) {
  const char* bad = nullptr;
  if (c.features.canny.low_threshold > c.features.canny.high_threshold) bad = "canny.high_threshold";
  else if (c.pass_distance_px[1] > c.max_search_px) bad = "pass.second_px";
  else if (c.pass_distance_px[2] > c.pass_distance_px[1]) bad = "pass.third_px";
  else if (c.pass_distance_px[0] > c.max_search_px) bad = "pass.max_search_px";
  else if (c.hypotheses.min_length_floor_frac > c.hypotheses.min_length_frac) bad = "hypothesis.min_length_floor_frac";
  else if (c.hypotheses.min_separation_floor_frac > c.hypotheses.min_separation_frac) bad = "hypothesis.min_separation_floor_frac";
  else if (c.texture.min_points > c.texture.max_points) bad = "klt.min_points";
  if (which != nullptr) *which = bad;
  return bad == nullptr ? Status::kOk : Status::kInvalidArgument;
}

}  // namespace mapfix
