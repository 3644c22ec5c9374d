#pragma once
// The seed's hypothesis search (section 6.1 step 2 and section 6.4), for frames whose prediction
// is poor.
//
// 1. Four line sets: the image's and the projected model's (at the prediction) near-vertical and
//    near-horizontal segments longer than a length floor, the longest few of each.
// 2. The horizontal shift that best aligns image and model verticals: the peak of the
//    cross-correlation of their column histograms, each line weighted by its length. It turns
//    the prediction about the camera's y axis before the resections start from it.
// 3. Hypotheses: two horizontal and two vertical lines from each side, drawn by a deterministic
//    generator, with the separation floors between the two of a kind; each side's pair sorted
//    top to bottom and left to right and paired in that order. To spend the budget on pairs that
//    can be right, the generator draws from the image-model pairings whose columns agree after
//    the shift (verticals) or whose rows are within the largest shift (horizontals), and keeps a
//    draw of two pairings only when both sides are in the same order and far enough apart.
// 4. Each hypothesis is tested with the line-to-line resection; it is accepted when its pose is
//    well determined (covariance tolerance) and inside the EKF's predicted error ellipsoid.
// 5. The accepted hypothesis whose pose matches the most model lines (nearest segments within the
//    score distance) wins; the tracker refines it as it refines a prediction.
// When a floor leaves fewer than two lines in a set, the floors are relaxed step by step (a small
// object never shows lines a quarter of the image long).
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/fuse/ekf.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/image/segments.hpp"
#include "mapfix/model/visible_lines.hpp"
#include "mapfix/resection/l2l.hpp"
#include "mapfix/track/line_matcher.hpp"

namespace mapfix {

struct HypothesisConfig {
  bool enabled = true;
  // Seed Table 6.1, as fractions of the image width (a quarter each in the seed).
  double min_length_frac = 0.25;
  double min_separation_frac = 0.25;
  double relax_factor = 0.5;  // floors multiplied by this while a set has fewer than 2 lines...
  double min_length_floor_frac = 0.04;      // ...but never below these
  double min_separation_floor_frac = 0.04;
  double line_angle_rad = 0.5236;  // 30 degrees off the image vertical / horizontal
  int max_lines_per_set = 12;      // the longest lines of each of the four sets
  int max_hypotheses = 48;         // L2L tests per frame (the time budget)
  double shift_bin_px = 4.0;       // column histogram bin
  double max_shift_frac = 0.25;    // largest shift searched, and largest row offset of paired horizontals
  double pair_tolerance_frac = 0.08;  // paired verticals' column disagreement after the shift
  // Covariance tolerance of an L2L hypothesis (the seed: 10 cm indoors, 50 cm outdoors).
  double max_relative_position_std = 0.1;
  double max_rotation_std_rad = 0.087;  // 5 degrees
  double score_distance_px = 4.0;       // model lines matched within this count for a hypothesis
  std::uint32_t seed = 12345;           // of the deterministic generator
};

struct HypothesisInput {
  Span<const VisibleSegment> visible;  // visible model segments at the prediction
  Span<const Segment2> model_2d;       // ... projected at the prediction (collapsed: a == b)
  Span<const LineSegment> image;       // extracted image segments
  Span<const Segment2> image_2d;       // ... as plain segments
  Pose predicted;
  // How far the prediction may be off in the image (the tracker: search_sigmas predicted pixel
  // sigmas); the shift search and the region of image lines are bounded by it and by max_shift_frac.
  double max_shift_px = 1e9;
};

struct HypothesisResult {
  Pose camera_T_model;
  double shift_px = 0.0;  // image minus model column of the verticals
  int tested = 0;         // L2L resections run
  int accepted = 0;       // of those, inside the covariance tolerance and the gate
  int score_lines = 0;    // model lines the winner matched
};

class HypothesisSearch {
 public:
  static std::size_t arenaBytes(const HypothesisConfig& config, const Intrinsics& intrinsics, std::size_t max_visible,
                                std::size_t max_matches);
  [[nodiscard]] Status init(const HypothesisConfig& config, const LineMatchConfig& match, double min_point_sigma_px,
                            const Camera& camera, std::size_t max_visible, std::size_t max_matches, Arena& arena);
  // kOk with *out set when some hypothesis was accepted; kNotFound when none was (out still says
  // how many were tested); kDegenerate when the line sets are too small to form one.
  [[nodiscard]] Status search(const HypothesisInput& in, const PoseEkf& ekf, HypothesisResult* out);

  struct SetLine {  // public for the arena's trivially-destructible check only
    std::uint32_t index;
    double length_px;
    Eigen::Vector2d mid;
  };
  struct Pairing {  // an image line and a model line of the same kind that may be the same line
    std::uint16_t image, model;
  };

 private:
  bool buildSets(const HypothesisInput& in, double min_length_px, double margin_px);
  double horizontalShift(double max_shift_px) const;
  void buildPairings(double shift_px, double max_shift_px);
  bool drawKind(int kind, double separation_px, std::uint32_t* picks);
  bool draw(double separation_px, std::uint32_t picks[8]);
  bool testHypothesis(const HypothesisInput& in, const std::uint32_t picks[8], const Pose& start, const PoseEkf& ekf,
                      Pose* pose);
  int score(const HypothesisInput& in, const Pose& pose);
  std::uint64_t nextRandom();

  HypothesisConfig config_;
  LineMatchConfig match_;
  double min_point_sigma_px_ = 0.5;
  Camera camera_;
  L2lResection l2l_;
  Span<SetLine> sets_[4];  // image vertical, image horizontal, model vertical, model horizontal
  std::size_t set_size_[4] = {0, 0, 0, 0};
  Span<Pairing> pairings_[2];  // vertical, horizontal: image x model pairs consistent with the shift
  std::size_t pairing_count_[2] = {0, 0};
  Span<double> histogram_[2];  // image and model vertical columns
  ExternalVector<Segment2> projected_;
  ExternalVector<LineMatch> matches_;
  Span<std::uint8_t> hit_;     // per visible segment: matched under the scored pose
  std::uint64_t rng_ = 0;
  bool initialized_ = false;
};

}  // namespace mapfix
