#pragma once
// Gravity-aligned vertical lines for the localizer, straight from the image segments
// (image/segments.hpp), as an alternative to the corner-paired Vertical Line Features.
//
// Why: a corner-paired feature needs a classified corner at both ends, so a wall corner or a
// pillar that runs out of the frame at the top or bottom (most of them indoors: a 3 m room seen
// from 1.5 m at f = 400 px) or is broken by furniture is never a feature, and the 10-degree image
// slope tolerance lets floor patterns near the nadir through. Here, with the AHRS roll and pitch,
// a segment is vertical when its two end rays have the same azimuth in the level frame (the plane
// through the camera and the segment holds the down axis), within `max_lean` (azimuth change
// per unit of tan(elevation), ~ the tilt error in radians). Collinear pieces (same azimuth,
// small vertical gap) are joined. The class comes from the arms at the line's ends: a
// non-vertical segment ending there and running right means a face on the right (Left line);
// ends with arms on both sides, or none, give the line in both classes (as the database stores
// folds between two visible faces).
//
// Usage: init() once with an arena (the per-frame scratch), then addFrame() per frame; nothing is
// allocated after init().
#include <cstdint>
#include <cstddef>

#include <Eigen/Core>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/image/segments.hpp"
#include "mapfix/locate/locate_types.hpp"

namespace mapfix {

struct VerticalLineConfig {
  double min_segment_px = 15.0;  // shorter segments are not looked at
  double min_length_px = 20.0;   // joined lines shorter than this (image) are dropped
  double max_lean = 0.035;       // |d azimuth| / |d tan(elevation)| of a vertical piece (~2 deg)
  double join_azimuth_rad = 0.006;  // pieces of one line: mid azimuths this close ...
  double join_gap = 0.15;           // ... and at most this far apart vertically (tan-elevation units)
  double arm_px = 6.0;              // a non-vertical segment ending this close to a line end is an arm
  double min_arm_px = 8.0;          // ... and at least this long
  // false: every line in both classes. Indoors the ends of a silhouette are often out of the frame
  // and the background lines ending on it (occlusion T-junctions) give the opposite class.
  bool classify = true;
  // > 0: lines with an end this close to the image border are dropped. Their ends are where the
  // frame cuts them, not model corners, and the two-line pose and the P2P take ends as corners.
  double border_px = 0.0;
  // > 0 (with the frame's image given to addFrame): an arm at a line end where the edge goes on
  // past the end (a grey step across the line's continuation on 60 % of this many pixels beyond
  // it) is not counted: that end is an occlusion T-junction (a background or clutter line ending
  // on a silhouette, or the silhouette's contrast changing there), not the face's corner.
  double continued_end_px = 0.0;
  int continued_step = 6;           // ... the grey-level step across (2 px either side) that counts
  std::uint32_t max_pieces = 512;   // vertical pieces per frame
};

class VerticalLineExtractor {
 public:
  static std::size_t arenaBytes(const VerticalLineConfig& config);
  [[nodiscard]] Status init(const VerticalLineConfig& config, Arena* arena);
  // Appends the frame's vertical lines (one or two QueryLines each) in `kind` view coordinates.
  // kCapacityExceeded when the pieces or `out` filled up (what fits is kept). The segments from
  // index scanned_from on are the plumb scan's (plumb_lines.hpp): they join and extend lines, but
  // a line end they set is where their step faded, so it gets no arms (no class, no corner end).
  // `image` (optional) is the frame, for continued_end_px.
  [[nodiscard]] Status addFrame(Span<const LineSegment> segments, const Camera& camera,
                                const Eigen::Matrix3d& camera_R_level, std::uint16_t frame, ViewKind kind,
                                IVector<QueryLine>* out, std::size_t scanned_from = SIZE_MAX,
                                ConstImageU8 image = ConstImageU8());

 private:
  struct Piece {
    Eigen::Vector2d top_view, bottom_view;  // view coordinates, top above bottom
    Eigen::Vector2d top_px, bottom_px;
    double weight;    // image length, for the joined azimuth
    std::int32_t root;
    std::uint8_t arms;  // bit 0: an arm runs right (face on the right), bit 1: left
    std::uint8_t scanned_ends;  // bit 0: the top end is a plumb-scan segment's, bit 1: the bottom
  };
  bool makePiece(const LineSegment& s, const Camera& camera, const Eigen::Matrix3d& camera_R_level,
                 ViewKind kind, Piece* piece) const;
  std::uint8_t armsAt(Span<const LineSegment> segments, const Eigen::Vector2d& end_px,
                      const Eigen::Vector2d& down_px) const;
  void joinPieces();
  bool edgeContinues(ConstImageU8 image, const Eigen::Vector2d& end_px, const Eigen::Vector2d& outward) const;
  Status emit(std::uint16_t frame, IVector<QueryLine>* out, const Camera& camera,
              const Eigen::Matrix3d& camera_R_level) const;

  VerticalLineConfig config_;
  ExternalVector<Piece> pieces_;
};

}  // namespace mapfix
