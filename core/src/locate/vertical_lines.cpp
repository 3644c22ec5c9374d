#include "mapfix/locate/vertical_lines.hpp"

#include <algorithm>
#include <cmath>

#include "mapfix/locate/hashing.hpp"

namespace mapfix {

namespace {

constexpr double kPi = 3.14159265358979;
// Piece::arms: bits 0-1 the arms' sides (the class), bits 2-3 whether the top / bottom end has an
// arm at all (a corner rather than a cut end).
constexpr std::uint8_t kArmRight = 1, kArmLeft = 2, kArmSides = 3, kTopArm = 4, kBottomArm = 8;
// Piece::scanned_ends: which of its ends come from a plumb-scan segment.
constexpr std::uint8_t kScannedTop = 1, kScannedBottom = 2;

double midX(const Eigen::Vector2d& top, const Eigen::Vector2d& bottom) {
  return 0.5 * (top.x() + bottom.x());
}

}  // namespace

std::size_t VerticalLineExtractor::arenaBytes(const VerticalLineConfig& config) {
  return sizeof(Piece) * config.max_pieces + alignof(Piece);
}

Status VerticalLineExtractor::init(const VerticalLineConfig& config, Arena* arena) {
  if (config.max_pieces == 0 || config.max_lean <= 0) return Status::kInvalidArgument;
  config_ = config;
  const Span<Piece> storage = arena->allocate<Piece>(config.max_pieces);
  if (storage.size() != config.max_pieces) return Status::kCapacityExceeded;
  pieces_.bind(storage);
  return Status::kOk;
}

bool VerticalLineExtractor::makePiece(const LineSegment& s, const Camera& camera,
                                      const Eigen::Matrix3d& camera_R_level, ViewKind kind,
                                      Piece* piece) const {
  if (s.length() < config_.min_segment_px) return false;
  const Eigen::Vector3d r0 = camera_R_level.transpose() * camera.unproject(s.p0);
  const Eigen::Vector3d r1 = camera_R_level.transpose() * camera.unproject(s.p1);
  if (!inFront(kind, r0) || !inFront(kind, r1)) return false;
  Eigen::Vector2d v0 = viewCoordinates(kind, r0), v1 = viewCoordinates(kind, r1);
  if (kind == ViewKind::kPanorama && std::abs(v1.x() - v0.x()) > kPi)
    v1.x() += v1.x() < v0.x() ? kTwoPi : -kTwoPi;
  const bool flip = v1.y() < v0.y();
  piece->top_view = flip ? v1 : v0;
  piece->bottom_view = flip ? v0 : v1;
  piece->top_px = flip ? s.p1 : s.p0;
  piece->bottom_px = flip ? s.p0 : s.p1;
  // The lean test: a vertical world line keeps its azimuth; AHRS tilt error leans it by about
  // the error (radians) per unit of tan(elevation). Floor lines converging on the nadir fail it
  // unless they pass within centimetres of the point below the camera.
  const double dy = piece->bottom_view.y() - piece->top_view.y();
  if (dy <= 0 || std::abs(piece->bottom_view.x() - piece->top_view.x()) > config_.max_lean * dy) return false;
  piece->weight = s.length();
  piece->root = -1;
  piece->arms = 0;
  return true;
}

// Arms at a line end: non-vertical segments with an end point near it; `down_px` is the line's
// own image direction (top to bottom), so "right" is right of a camera looking along it.
std::uint8_t VerticalLineExtractor::armsAt(Span<const LineSegment> segments, const Eigen::Vector2d& end_px,
                                           const Eigen::Vector2d& down_px) const {
  const Eigen::Vector2d right(down_px.y(), -down_px.x());
  std::uint8_t arms = 0;
  const double near_sq = config_.arm_px * config_.arm_px;
  for (const LineSegment& s : segments) {
    if (s.length() < config_.min_arm_px || std::abs(s.direction.dot(down_px)) > 0.87) continue;
    const bool at0 = (s.p0 - end_px).squaredNorm() < near_sq, at1 = (s.p1 - end_px).squaredNorm() < near_sq;
    if (!at0 && !at1) continue;
    const Eigen::Vector2d arm = at0 ? Eigen::Vector2d(s.p1 - s.p0) : Eigen::Vector2d(s.p0 - s.p1);
    arms |= arm.dot(right) > 0 ? kArmRight : kArmLeft;
  }
  return arms;
}

// Whether the line's edge goes on past `end_px` (direction `outward`): the grey step across it,
// 2 px either side, at least continued_step on 60 % of the continued_end_px pixels from 3 px
// beyond the end. Pixels off the frame do not count as a step (a frame-cut end is not continued).
bool VerticalLineExtractor::edgeContinues(ConstImageU8 image, const Eigen::Vector2d& end_px,
                                          const Eigen::Vector2d& outward) const {
  const Eigen::Vector2d normal(-outward.y(), outward.x());
  const int samples = std::max(1, int(config_.continued_end_px));
  int steps = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector2d p = end_px + (3.0 + i) * outward;
    const Eigen::Vector2d a = p + 2.0 * normal, b = p - 2.0 * normal;
    const int ax = int(std::lround(a.x())), ay = int(std::lround(a.y()));
    const int bx = int(std::lround(b.x())), by = int(std::lround(b.y()));
    if (!image.contains(ax, ay) || !image.contains(bx, by)) continue;
    steps += std::abs(int(image.at(ax, ay)) - int(image.at(bx, by))) >= config_.continued_step ? 1 : 0;
  }
  return steps >= 0.6 * samples;
}

// Pieces of one line (mid azimuths within join_azimuth_rad, vertical gap at most join_gap) share
// a root: the piece with the topmost end, which then spans the group.
void VerticalLineExtractor::joinPieces() {
  std::sort(pieces_.begin(), pieces_.end(),
            [](const Piece& a, const Piece& b) { return a.top_view.y() < b.top_view.y(); });
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    Piece& p = pieces_[i];
    for (std::size_t j = 0; j < i && p.root < 0; ++j) {
      Piece& r = pieces_[j];
      if (r.root >= 0) continue;
      const double dx =
          std::remainder(midX(p.top_view, p.bottom_view) - midX(r.top_view, r.bottom_view), kTwoPi);
      if (std::abs(dx) > config_.join_azimuth_rad || p.top_view.y() - r.bottom_view.y() > config_.join_gap)
        continue;
      p.root = std::int32_t(j);
      if (p.bottom_view.y() > r.bottom_view.y()) {
        r.bottom_view = p.bottom_view;
        r.bottom_px = p.bottom_px;
        r.scanned_ends = std::uint8_t((r.scanned_ends & kScannedTop) | (p.scanned_ends & kScannedBottom));
      }
      r.weight += p.weight;
    }
  }
}

Status VerticalLineExtractor::emit(std::uint16_t frame, IVector<QueryLine>* out, const Camera& camera,
                                   const Eigen::Matrix3d& camera_R_level) const {
  const Intrinsics& k = camera.intrinsics();
  const double b = config_.border_px;
  const auto at_border = [&](const Eigen::Vector2d& px) {
    return b > 0 && (px.x() < b || px.y() < b || px.x() > k.width - 1 - b || px.y() > k.height - 1 - b);
  };
  for (const Piece& p : pieces_) {
    if (p.root >= 0 || (p.bottom_px - p.top_px).norm() < config_.min_length_px) continue;
    if (at_border(p.top_px) || at_border(p.bottom_px)) continue;
    QueryLine q;
    q.top_px = p.top_px;
    q.bottom_px = p.bottom_px;
    q.top_ray = (camera_R_level.transpose() * camera.unproject(p.top_px)).normalized();
    q.bottom_ray = (camera_R_level.transpose() * camera.unproject(p.bottom_px)).normalized();
    q.top_view = p.top_view;
    q.bottom_view = p.bottom_view;
    q.frame = frame;
    q.corner_ends =
        std::uint8_t(((p.arms & kTopArm) ? kTopCorner : 0) | ((p.arms & kBottomArm) ? kBottomCorner : 0));
    // One arm side: that class; both or none: the line could be either, as a database fold is.
    const std::uint8_t sides = p.arms & kArmSides;
    if (sides != kArmLeft) {
      q.side = VlfSide::kLeft;
      if (!out->push_back(q)) return Status::kCapacityExceeded;
    }
    if (sides != kArmRight) {
      q.side = VlfSide::kRight;
      if (!out->push_back(q)) return Status::kCapacityExceeded;
    }
  }
  return Status::kOk;
}

Status VerticalLineExtractor::addFrame(Span<const LineSegment> segments, const Camera& camera,
                                       const Eigen::Matrix3d& camera_R_level, std::uint16_t frame,
                                       ViewKind kind, IVector<QueryLine>* out, std::size_t scanned_from,
                                       ConstImageU8 image) {
  pieces_.clear();
  Status status = Status::kOk;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    Piece piece;
    if (!makePiece(segments[i], camera, camera_R_level, kind, &piece)) continue;
    piece.scanned_ends = i >= scanned_from ? std::uint8_t(kScannedTop | kScannedBottom) : std::uint8_t(0);
    if (!pieces_.push_back(piece)) {
      status = Status::kCapacityExceeded;
      break;
    }
  }
  joinPieces();
  for (Piece& p : pieces_) {
    if (p.root >= 0) continue;
    const Eigen::Vector2d down = (p.bottom_px - p.top_px).normalized();
    // An end the plumb scan set is where its step faded, not a corner: no arms there; nor at an end
    // the edge goes on past (continued_end_px).
    const bool check = config_.continued_end_px > 0 && image.valid();
    const bool top_open = (p.scanned_ends & kScannedTop) || (check && edgeContinues(image, p.top_px, -down));
    const bool bottom_open =
        (p.scanned_ends & kScannedBottom) || (check && edgeContinues(image, p.bottom_px, down));
    const std::uint8_t top = top_open ? 0 : armsAt(segments, p.top_px, down);
    const std::uint8_t bottom = bottom_open ? 0 : armsAt(segments, p.bottom_px, down);
    p.arms = std::uint8_t((config_.classify ? top | bottom : 0) | (top != 0 ? kTopArm : 0) |
                          (bottom != 0 ? kBottomArm : 0));
  }
  const Status emitted = emit(frame, out, camera, camera_R_level);
  return ok(emitted) ? status : emitted;
}

}  // namespace mapfix
