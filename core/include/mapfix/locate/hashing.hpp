#pragma once
// Geometric hashing of Vertical Line Features (seed 7.1, 7.2.1.3, 7.3.3): the parts database build
// and query share, so both quantize identically.
//
// Fixed point: canonical coordinates are Q16.16 in an int32 (1/65536 canonical units, saturated at
// +-32767); table bins are integer divisions of them, so an x86 build and an ARM board put a point
// in the same bin even when their floating point differs in the last bit.
//
// Conventional (seed 7.2.1.3): a basis is two lines a (left) and b (right); the homography maps a's
// top/bottom to (-0.5, 0.5)/(-0.5, -0.5) and b's to (0.5, 0.5)/(0.5, -0.5). Every other line's end
// points are hashed into a 2D table keyed also by the Left/Right classes of a, b and the point's
// line, so a Left feature only ever meets Left features.
//
// Enhanced (seed 7.3.3): in a 360-degree panorama a line and its duplicate one turn later form the
// basis; the lines in between are hashed by their midpoints' canonical x into `enhanced_bins`
// bins of 1 / enhanced_bins units (0.04 for 25). The series of bin counts (one per class, Left
// then Right, so 2 x bins values) is compared by normalized cross-correlation.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/span.hpp"
#include "mapfix/locate/locate_types.hpp"

namespace mapfix {

using Fixed = std::int32_t;  // Q16.16
constexpr int kFixedShift = 16;
constexpr Fixed kFixedOne = Fixed(1) << kFixedShift;
Fixed toFixed(double value);  // rounded, saturated to +-32767 units; NaN -> saturated high
inline double fromFixed(Fixed value) { return double(value) / double(kFixedOne); }

constexpr double kTwoPi = 6.283185307179586;

// View coordinates of a ray in a level (NED) frame; kPerspective needs ray.x() > 0 (checked by
// inFront()).
Eigen::Vector2d viewCoordinates(ViewKind kind, const Eigen::Vector3d& ray_level);
bool inFront(ViewKind kind, const Eigen::Vector3d& ray_level);

// A line as hashing sees it.
struct HashLine {
  Eigen::Vector2d top = Eigen::Vector2d::Zero();
  Eigen::Vector2d bottom = Eigen::Vector2d::Zero();
  VlfSide side = VlfSide::kLeft;
  double length() const { return (bottom - top).norm(); }
  Eigen::Vector2d mid() const { return 0.5 * (top + bottom); }
};
HashLine hashLine(const DbLine& line);
HashLine hashLine(const QueryLine& line);

// The homography mapping the four basis points onto the canonical square (see above); false when
// three of them are collinear.
bool basisHomography(const HashLine& a, const HashLine& b, Eigen::Matrix3d* canonical_H_view);
// Canonical coordinates of a view point in Q16.16; false when it maps to infinity.
bool toCanonical(const Eigen::Matrix3d& canonical_H_view, const Eigen::Vector2d& p_view, Fixed* x, Fixed* y);

// Bases both sides take: a left of b, both at least min_basis_length long, at least
// min_basis_separation apart (horizontally). basisScore ranks them: longer and wider first.
bool isBasisPair(const HashConfig& config, const HashLine& a, const HashLine& b);
double basisScore(const HashLine& a, const HashLine& b);

// A query basis: lines a (left) and b (right) and its basisScore.
struct QueryBasis {
  double score = 0;
  std::uint32_t a = 0, b = 0;
};
// Keeps, in order, the bases of `ranked` (best first) whose two lines are each in fewer than
// max_per_line bases kept before, until `limit` are kept; returns how many (they are moved to the
// front). uses[i] counts line i's bases (zeroed here; one entry per query line). The best-scored
// bases share their lines (a long line pairs with every other), so an uncapped list reads the
// table again and again for correspondences of the same few lines.
std::size_t spreadBasesOverLines(Span<QueryBasis> ranked, std::size_t limit, std::uint32_t max_per_line,
                                 Span<std::uint8_t> uses);

// Conventional table: the number of keys, and the key of a hashed point (-1 outside the table).
std::uint32_t conventionalKeyCount(const HashConfig& config);
std::int32_t conventionalKey(const HashConfig& config, VlfSide a, VlfSide b, VlfSide point, Fixed x, Fixed y);
// Bins per axis and the bin of one Q16.16 coordinate (-1 outside).
std::int32_t conventionalBinsPerAxis(const HashConfig& config);
std::int32_t conventionalBin(const HashConfig& config, Fixed c);

// Enhanced series of basis line `basis` in a panorama whose lines are sorted by azimuth.
// enhancedCounts writes the 2 * config.enhanced_bins bin counts (Left then Right, saturated at
// kMaxSeriesCount); enhancedSeries the same smoothed by (1, 2, 1), as the database stores them.
constexpr std::uint32_t kMaxEnhancedBins = 1024;
constexpr std::uint8_t kMaxSeriesCount = 63;
void enhancedCounts(const HashConfig& config, Span<const HashLine> lines, std::size_t basis,
                    std::uint8_t* out);
void enhancedSeries(const HashConfig& config, Span<const HashLine> lines, std::size_t basis,
                    std::uint8_t* out);
// The counts back from a stored (smoothed) series of 2 * bins values; false when the series is not
// the smoothing of integer counts (then `counts` holds the nearest).
bool unsmoothSeries(const std::uint8_t* series, std::uint32_t bins, std::uint8_t* counts);

// How two series are compared (LocalizerConfig::similarity).
//   kNcc       the seed's normalized cross-correlation of the smoothed series: every query line
//              the database series lacks (clutter) costs as much as a missing model line.
//   kCoverage  one-sided: the share of the model series' lines that find a query line of the
//              same class in their bin (credit 1) or, failing that, in a neighbouring bin
//              (`neighbour_credit`), each query line used once; extra query lines cost nothing.
enum class SeriesSimilarity : std::uint8_t { kNcc, kCoverage };
// Normalized cross-correlation of two count series; 0 when either is constant.
double normalizedCrossCorrelation(const std::uint8_t* a, const std::uint8_t* b, std::size_t n);
// Coverage of the model counts by the query counts (2 * bins values each, from enhancedCounts or
// unsmoothSeries); 0 for an empty model series.
double seriesCoverage(const std::uint8_t* model, const std::uint8_t* query, std::uint32_t bins,
                      double neighbour_credit);
// The coverage a model line in a random bin of each class would get by chance from these query
// counts (chance[0] Left, chance[1] Right): the share of the class's bins with a query line, plus
// neighbour_credit x the share with one only next to them. A query crowded with clutter covers
// much by chance; seriesCoverageAboveChance scores (coverage - chance) / (1 - chance), 0 when the
// query covers everything.
void seriesChance(const std::uint8_t* query, std::uint32_t bins, double neighbour_credit, double* chance);
double seriesCoverageAboveChance(const std::uint8_t* model, const std::uint8_t* query, std::uint32_t bins,
                                 double neighbour_credit, const double* chance);

}  // namespace mapfix
