#pragma once
// The Castle-simu eval's per-frame funnel (`castle --funnel 1`): where each frame is lost, against
// the truth, in the localizer's order (docs/LOCALIZATION.md section 7 "Castle-simu", session 10).
#include <cstdint>

#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/locate_frames.hpp"

namespace mapfix::locate_eval {

// The first stage that fails. Truth-labelled: a query line and a database line are a true match
// when the line's model edge, projected under the true pose, lands on the query line (same class,
// midpoints within the localizer's match tolerance across, heights overlapping by half).
enum class CastleLoss : std::uint8_t {
  kRight,             // located within 2 cm / 2 deg
  kWrong,             // located, off
  kNoTrueCandidate,   // hashing proposed fewer than two true matches of one view: no true basis voted
  kNoTrueHypothesis,  // no verified view's best hypothesis is at the true place
  kRival,             // one is, but the chosen best hypothesis is another place
  kRefused,           // the best is the true place and is refused (LocateResult::reason)
};

const char* castleLossName(CastleLoss loss);

struct CastleFrameFunnel {
  CastleLoss loss = CastleLoss::kRight;
  std::uint32_t true_lines = 0;       // query lines with a true match in some view
  // Model lines the true pose finds, counted as the consistency test counts (refined tolerance, the
  // view's lines and its neighbours', each edge once): below min_inliers no hypothesis can pass.
  std::uint32_t support = 0;
  std::uint32_t support_view = 0;     // the view (with its neighbours) where it finds most
  std::uint32_t true_candidates = 0;  // of LocateResult::candidates
  std::uint32_t candidate_views = 0;  // views with two true candidates of distinct query lines
  double nearest_m = -1.0, nearest_deg = -1.0;  // the verified hypothesis nearest the truth (-1: none)
  double best_m = -1.0, best_deg = -1.0;        // the chosen best hypothesis from the truth (-1: none)
  double rival_m = -1.0, rival_deg = -1.0;      // the ambiguity rule's rival from the truth (-1: none)
};

// `within`: located within 2 cm / 2 deg. The query is the locator's last (FrameLocator::query()).
CastleFrameFunnel castleFunnel(const io::FrameLocator& locator, const LocateDb& db, const io::LocateOutcome& out,
                               const Pose& truth, bool within);

}  // namespace mapfix::locate_eval
