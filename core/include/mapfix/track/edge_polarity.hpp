#pragma once
// Edge polarity: which side of an edge is bright. A door leaf's edge and the edge of the frame
// beside it run parallel a few pixels apart and differ in the sign of the contrast across them;
// so do a cabinet's side and the wall corner behind it. The matcher (line_matcher.hpp,
// MatchPolarity) refuses a pair whose signs disagree once a model line's sign is known. Each model
// edge learns its sign from the matches of accepted poses over frames (as ViSP's moving edges keep
// the contrast sign of each site), so nothing has to be known about the scene's shading.
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/track/line_matcher.hpp"

namespace mapfix {

struct EdgePolarityConfig {
  bool enabled = false;
  double offset_px = 2.0;          // grey samples this far either side of the segment
  int samples = 8;                 // sample pairs along the segment
  double min_contrast = 8.0;       // mean grey difference below which a segment has no sign
  int known_after = 2;             // net count of agreeing accepted matches before a line's sign is used
  double learn_distance_px = 0.0;  // segments this near a line at an accepted pose vote (0: the finest pass)
  std::size_t max_edges = 65536;  // model edges with a memory (arena bytes, one each); later ones never learn
};

// The contrast sign of `s` in `image`: +1 when the side left of a->b (normal (-d.y, d.x)) is
// brighter, -1 when darker, 0 when the mean difference is below min_contrast or fewer than half
// the sample pairs fall inside the image. Nearest-pixel samples; no allocation.
std::int8_t segmentPolarity(ConstImageU8 image, const Segment2& s, const EdgePolarityConfig& config);

// The learned sign of every model edge, relative to its ModelEdge direction p_model[0] ->
// p_model[1] projected into the image (a 3D edge's sides stay on the same sides of its
// projection from any viewpoint that sees the same faces).
class EdgePolarityMemory {
 public:
  // Memory for min(edges, config.max_edges) edges.
  [[nodiscard]] Status init(std::size_t edges, const EdgePolarityConfig& config, Arena& arena);
  void reset();  // forget every sign (a restart: the scene may be lit otherwise)
  // +1 / -1 once known_after net agreeing observations were made, else 0.
  std::int8_t known(std::uint32_t edge) const;
  // One observation (+1 / -1; 0 is ignored) from an accepted match; the count saturates at
  // 2 known_after, so a sign that was learned from clutter is unlearned by as many right ones.
  void learn(std::uint32_t edge, std::int8_t observed);

 private:
  EdgePolarityConfig config_;
  Span<std::int8_t> score_;
};

}  // namespace mapfix
