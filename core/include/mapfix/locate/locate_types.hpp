#pragma once
// The records absolute localization works on (seed chapter 7): Vertical Line Features of database
// views and of a query, in "view coordinates" of a gravity-aligned frame, so that vertical lines
// are vertical whatever the camera's roll and pitch:
//
//   kPerspective  (east/north, down/north) of a ray in a level frame whose north is the view's
//                 heading: the normalized image of a level pinhole camera looking north.
//   kPanorama     (azimuth = atan2(east, north), down / horizontal distance): a cylindrical
//                 360-degree panorama of unit radius; vertical lines stay vertical (seed 7.3.1).
//
// Level frames are North-East-Down (geometry/level_frame.hpp). Db records are plain structs of
// fixed-width fields with no padding, written to the database file as they are (locate_db.hpp).
#include <Eigen/Core>
#include <cstdint>

namespace mapfix {

enum class ViewKind : std::uint8_t { kPerspective = 0, kPanorama = 1 };
// Seed 7.2.1.2: a Left Vertical Line Feature borders a face on its right (a facade's left edge).
enum class VlfSide : std::uint8_t { kLeft = 0, kRight = 1 };

// One Vertical Line Feature of a database view (88 bytes).
struct DbLine {
  double top_view[2];  // view coordinates of the top end
  double bottom_view[2];
  double top_model[3];  // the model points they are the images of, metres
  double bottom_model[3];
  std::uint32_t side;  // VlfSide
  std::uint32_t edge;  // index of the model edge (SceneView::edges) at build time
};
static_assert(sizeof(DbLine) == 88, "DbLine is a file record");

// A query line and the database line matched to it (hashing's candidates, a hypothesis's inliers).
struct LineCorrespondence {
  std::uint32_t query = 0;  // index into LocateQuery::lines
  std::uint32_t line = 0;   // index into LocateDb::lines
  float score = 0.0f;       // series similarity (enhanced) or votes (conventional)
};

// One database view (128 bytes): a facade view (kPerspective) or a panorama (kPanorama).
struct DbView {
  double camera_T_model[12];  // row-major [R | t] of the view's level camera looking along its heading
  std::uint32_t kind;         // ViewKind
  std::uint32_t first_line;   // into the lines, sorted left to right (by azimuth for panoramas)
  std::uint32_t line_count;
  std::uint32_t group;        // facade group or grid cell, for reports
  std::uint32_t first_basis;  // into the conventional bases
  std::uint32_t basis_count;
  std::uint32_t first_series;  // into the enhanced series (one per line for panoramas, else none)
  std::uint32_t reserved;
};
static_assert(sizeof(DbView) == 128, "DbView is a file record");

// A conventional basis: two lines of one view, a left of b (8 bytes).
struct DbBasis {
  std::uint32_t view;
  std::uint16_t a, b;  // line indices within the view
};
static_assert(sizeof(DbBasis) == 8, "DbBasis is a file record");

// One Vertical Line Feature of a query: a frame, or a yaw sweep of frames merged by azimuth.
constexpr std::uint8_t kTopCorner = 1, kBottomCorner = 2;

struct QueryLine {
  Eigen::Vector2d top_view = Eigen::Vector2d::Zero();  // view coordinates in the query's level frame
  Eigen::Vector2d bottom_view = Eigen::Vector2d::Zero();
  Eigen::Vector3d top_ray = Eigen::Vector3d::UnitX();  // unit rays in the query's level frame
  Eigen::Vector3d bottom_ray = Eigen::Vector3d::UnitX();
  Eigen::Vector2d top_px = Eigen::Vector2d::Zero();  // distorted pixels in its frame (for P2P)
  Eigen::Vector2d bottom_px = Eigen::Vector2d::Zero();
  std::uint16_t frame = 0;  // index into the query's frames
  VlfSide side = VlfSide::kLeft;
  // Which ends are corners of the model edge (kTopCorner | kBottomCorner), not where the line was
  // cut by the frame, an occluder or low contrast: only corner ends are control points of the refits
  // and the resection. Corner-paired features have both; gravity-aligned segment lines those with arms.
  std::uint8_t corner_ends = 3;
  double length() const { return (bottom_view - top_view).norm(); }
};

// A straight image segment of a frame, any direction (distorted pixels; image/segments.hpp): a sweep's
// pitch observations in the all-frames resection (LocalizerConfig::sweep_vanishing_points).
struct QuerySegment {
  Eigen::Vector2d p0_px = Eigen::Vector2d::Zero(), p1_px = Eigen::Vector2d::Zero();
  std::uint16_t frame = 0;
};

// A frame of a query: camera_R_level maps the query's level frame into this camera (AHRS roll and
// pitch, yaw relative to the other frames of a sweep; the sweep's own yaw offset is unknown).
struct QueryFrame {
  Eigen::Matrix3d camera_R_level = Eigen::Matrix3d::Identity();
};

// What the hashing of database and query shares; stored in the database header so a query uses
// the thresholds its database was built with.
struct HashConfig {
  // Basis lines (seed 7.2.2, Table 7.2): long and spread across the view, in view units
  // (perspective: normalized, ~ pixels / focal; panorama: radians).
  double min_basis_length = 0.08;
  double min_basis_separation = 0.15;
  // Conventional 2D table: canonical coordinates in [-range, range)^2, square bins.
  double conventional_range = 2.0;
  double conventional_bin = 0.05;
  // Enhanced 1D table (seed 7.3.3): 25 bins of 0.04 canonical units between a line and its duplicate.
  std::uint32_t enhanced_bins = 25;
  // Only lines at least this long make and fill enhanced series (seed Table 7.9: half the
  // panorama height; here in tan(elevation) units, 0.3 ~ 17 degrees of elevation).
  double min_series_length = 0.3;
  // Bases kept per view, best first (length x separation): bounds the database size.
  std::uint32_t max_bases_per_view = 300;
};

}  // namespace mapfix
