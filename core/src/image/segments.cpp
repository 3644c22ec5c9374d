#include "mapfix/image/segments.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <utility>

namespace mapfix {
namespace {

constexpr int kMaxImageSide = 8192;  // keeps the squared cross products of the splitter in int64
constexpr std::size_t kSplitStack = 512;

std::uint32_t pack(int x, int y) { return (std::uint32_t(y) << 16) | std::uint32_t(x); }
int unpackX(std::uint32_t p) { return int(p & 0xffff); }
int unpackY(std::uint32_t p) { return int(p >> 16); }

bool isUnvisitedEdge(std::uint8_t code) {
  return (code & (edge_code::kMask | edge_code::kVisited)) == edge_code::kEdge;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The first interior chain point of range (i0, i1) farthest from the chord i0 -> i1 = (dx, dy), and
// its squared cross product (-1 when the range has no interior point). |cross| fits int32 (sides
// below 8192), so a max-reduction the compiler vectorizes finds the distance and a second scan the
// first point at it: the point the scalar first-maximum search picked.
std::uint32_t farthestFromChord(Span<const std::uint32_t> chain, std::uint32_t i0, std::uint32_t i1, int dx, int dy,
                                std::int64_t* worst) {
  const int px = unpackX(chain[i0]), py = unpackY(chain[i0]);
  auto absCross = [&](std::uint32_t p) {
    const int c = dx * (unpackY(p) - py) - dy * (unpackX(p) - px);
    return c < 0 ? -c : c;
  };
  int best = -1;
  for (std::uint32_t i = i0 + 1; i < i1; ++i) best = std::max(best, absCross(chain[i]));
  *worst = best < 0 ? -1 : std::int64_t(best) * best;
  std::uint32_t k = i0 + 1;
  while (k < i1 && absCross(chain[k]) != best) ++k;
  return k < i1 ? k : i0;
}

}  // namespace

double LineFit::normalDistance(const Eigen::Vector2d& p) const { return std::abs(cross2(direction, p - centroid)); }

LineFit fitLine(const LineMoments& m) {
  LineFit f;
  if (m.n < 2) return f;
  const double n = double(m.n);
  const double cx = double(m.sx) / n, cy = double(m.sy) / n;
  const double a = double(m.sxx) / n - cx * cx, b = double(m.sxy) / n - cx * cy, c = double(m.syy) / n - cy * cy;
  const double half_diff = 0.5 * (a - c);
  const double r = std::sqrt(half_diff * half_diff + b * b);
  const double l1 = 0.5 * (a + c) + r, l2 = 0.5 * (a + c) - r;
  Eigen::Vector2d v = a >= c ? Eigen::Vector2d(l1 - c, b) : Eigen::Vector2d(b, l1 - a);
  const double norm = v.norm();
  if (!(norm > 0.0)) return f;  // all points coincide
  f.direction = v / norm;
  f.centroid = Eigen::Vector2d(cx / 256.0, cy / 256.0);
  f.sigma_px = std::sqrt(l2 > 0.0 ? l2 : 0.0) / 256.0;
  f.valid = true;
  return f;
}

std::size_t SegmentExtractor::requiredBytes(const SegmentConfig& config, int width, int height) {
  const double cell = config.merge_gap_px > 1.0 ? config.merge_gap_px : 1.0;
  const std::size_t cells = std::size_t(width / cell + 2) * std::size_t(height / cell + 2);
  return std::size_t(config.max_pieces) * (sizeof(Piece) + 4 * sizeof(std::uint32_t) + sizeof(std::uint64_t)) +
         (2 * cells + 1) * sizeof(std::uint32_t) + 192;
}

Status SegmentExtractor::init(const SegmentConfig& config, int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide) return Status::kInvalidArgument;
  if (config.min_piece_pixels < 3 || config.max_pieces <= 0 || config.max_segments <= 0 ||
      !(config.split_tolerance_px > 0.0) || !(config.merge_gap_px >= 0.0))
    return Status::kInvalidArgument;
  config_ = config;
  width_ = width;
  height_ = height;
  cell_px_ = config.merge_gap_px > 1.0 ? config.merge_gap_px : 1.0;
  grid_w_ = int(width / cell_px_) + 2;
  grid_h_ = int(height / cell_px_) + 2;
  Span<Piece> pieces = arena.allocate<Piece>(std::size_t(config.max_pieces));
  cell_start_ = arena.allocate<std::uint32_t>(std::size_t(grid_w_) * std::size_t(grid_h_) + 1);
  cell_next_ = arena.allocate<std::uint32_t>(std::size_t(grid_w_) * std::size_t(grid_h_));
  cell_items_ = arena.allocate<std::uint32_t>(std::size_t(config.max_pieces) * 2);
  end_cell_ = arena.allocate<std::uint32_t>(std::size_t(config.max_pieces) * 2);
  failed_ = arena.allocate<std::uint64_t>(std::size_t(config.max_pieces));
  if (pieces.empty() || cell_start_.empty() || cell_next_.empty() || cell_items_.empty() || end_cell_.empty() ||
      failed_.empty())
    return Status::kCapacityExceeded;
  pieces_.bind(pieces);
  const double tol = config.split_tolerance_px;
  split_tol_q8sq_ = std::int64_t(tol * tol * 256.0 + 0.5);
  return Status::kOk;
}

// Follows unvisited edge pixels from (x, y) in both directions; returns the chain length. Every
// pixel is marked visited when stored, so the chain never exceeds the number of edge pixels.
std::size_t SegmentExtractor::traceChain(ImageView<std::uint8_t> edges, int x, int y,
                                         Span<std::uint32_t> chain) const {
  static constexpr int kDx[8] = {1, 0, -1, 0, 1, -1, -1, 1};  // 4-neighbours first: no skipped
  static constexpr int kDy[8] = {0, 1, 0, -1, 1, 1, -1, -1};  // pixels on a staircase
  std::size_t n = 0;
  edges.at(x, y) |= edge_code::kVisited;
  chain[n++] = pack(x, y);
  for (int pass = 0; pass < 2; ++pass) {
    int cx = x, cy = y;
    for (;;) {
      int k = 0;
      while (k < 8 && !isUnvisitedEdge(edges.at(cx + kDx[k], cy + kDy[k]))) ++k;
      if (k == 8 || n == chain.size()) break;
      cx += kDx[k];
      cy += kDy[k];
      edges.at(cx, cy) |= edge_code::kVisited;
      chain[n++] = pack(cx, cy);
    }
    if (pass == 0) {  // reverse, so the second pass appends on the seed's other side
      for (std::size_t i = 0, j = n - 1; i < j; ++i, --j) {
        const std::uint32_t t = chain[i];
        chain[i] = chain[j];
        chain[j] = t;
      }
    }
  }
  return n;
}

// Douglas-Peucker with an explicit stack of index ranges, left piece first.
Status SegmentExtractor::splitChain(const EdgeDetector& detector, Span<const std::uint32_t> chain) {
  struct Range {
    std::uint32_t i0, i1;
  };
  FixedVector<Range, kSplitStack> stack;
  Status status = Status::kOk;
  const std::size_t min_pixels = std::size_t(config_.min_piece_pixels);
  if (chain.size() < min_pixels) return status;
  (void)stack.push_back(Range{0, std::uint32_t(chain.size() - 1)});
  while (!stack.empty()) {
    const Range r = stack.back();
    stack.pop_back();
    if (r.i1 - r.i0 + 1 < min_pixels) continue;
    const int px = unpackX(chain[r.i0]), py = unpackY(chain[r.i0]);
    const std::int64_t dx = unpackX(chain[r.i1]) - px, dy = unpackY(chain[r.i1]) - py;
    const std::int64_t len2 = dx * dx + dy * dy;
    std::int64_t worst = -1;
    std::uint32_t k = r.i0;
    if (len2 > 0) {
      k = farthestFromChord(chain, r.i0, r.i1, int(dx), int(dy), &worst);
    } else {
      for (std::uint32_t i = r.i0 + 1; i < r.i1; ++i) {  // a closed loop: the farthest point
        const std::int64_t rx = unpackX(chain[i]) - px, ry = unpackY(chain[i]) - py;
        if (rx * rx + ry * ry > worst) {
          worst = rx * rx + ry * ry;
          k = i;
        }
      }
    }
    const std::int64_t limit = split_tol_q8sq_ * (len2 > 0 ? len2 : 1);
    if (worst * 256 <= limit) {
      if (!ok(addPiece(detector, chain, r.i0, r.i1))) status = Status::kCapacityExceeded;
      continue;
    }
    if (stack.size() + 2 > kSplitStack) {
      status = Status::kCapacityExceeded;
      continue;
    }
    (void)stack.push_back(Range{k, r.i1});
    (void)stack.push_back(Range{r.i0, k});
  }
  return status;
}

Status SegmentExtractor::addPiece(const EdgeDetector& detector, Span<const std::uint32_t> chain, std::size_t i0,
                                  std::size_t i1) {
  Piece piece;
  const EdgePointReader reader(detector);
  std::int64_t first[2] = {0, 0}, last[2] = {0, 0};
  for (std::size_t i = i0; i <= i1; ++i) {
    reader.pointQ8(unpackX(chain[i]), unpackY(chain[i]), &last[0], &last[1]);
    piece.m.add(last[0], last[1]);
    if (i == i0) {
      first[0] = last[0];
      first[1] = last[1];
    }
  }
  piece.end[0] = Eigen::Vector2d(double(first[0]) / 256.0, double(first[1]) / 256.0);
  piece.end[1] = Eigen::Vector2d(double(last[0]) / 256.0, double(last[1]) / 256.0);
  piece.fit = fitLine(piece.m);
  piece.parent = std::int32_t(pieces_.size());
  return pieces_.append(piece);
}

Status SegmentExtractor::traceAll(const EdgeDetector& detector) {
  ImageView<std::uint8_t> edges = detector.edgeMap();
  Span<std::uint32_t> chain = detector.scratch();
  Status status = Status::kOk;
  auto traceFrom = [&](int x, int y) {
    const std::size_t n = traceChain(edges, x, y, chain);
    if (!ok(splitChain(detector, Span<const std::uint32_t>(chain.data(), n)))) status = Status::kCapacityExceeded;
  };
  constexpr int kChunk = EdgeDetector::kCodeChunk;
  const int full = width_ / kChunk * kChunk;
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = edges.row(y);
    const std::uint8_t* live = detector.liveChunks(y);
    for (int x0 = 0; x0 < full; x0 += kChunk) {
      if (live[x0 / kChunk] == 0) continue;  // detect() left only zero codes here: not even read
      for (int x = x0; x < x0 + kChunk; x += 8) {  // eight codes at a time
        const std::uint64_t w = loadCodes(row + x);
        std::uint64_t seeds = w & kBit1PerByte & ~((w >> 3) & kBit1PerByte);  // kEdge without kVisited
        for (; seeds != 0; seeds &= seeds - 1) {
          const int i = firstByte(seeds);
          if (isUnvisitedEdge(row[x + i])) traceFrom(x + i, y);  // an earlier chain may have taken it
        }
      }
    }
    for (int x = full; x < width_; ++x)
      if (isUnvisitedEdge(row[x])) traceFrom(x, y);
  }
  return status;
}

std::int32_t SegmentExtractor::root(std::int32_t i) {
  while (pieces_[std::size_t(i)].parent != i) {
    Piece& p = pieces_[std::size_t(i)];
    p.parent = pieces_[std::size_t(p.parent)].parent;  // path halving
    i = p.parent;
  }
  return i;
}

// Proximity and parallelism of the two groups, then the straightness of their union.
bool SegmentExtractor::tryMerge(std::int32_t a, std::int32_t b) {
  std::int32_t ra = root(a), rb = root(b);
  if (ra == rb) return false;
  if (rb < ra) std::swap(ra, rb);
  Piece& pa = pieces_[std::size_t(ra)];
  Piece& pb = pieces_[std::size_t(rb)];
  const LineFit& fa = pa.fit;
  const LineFit& fb = pb.fit;
  if (!fa.valid || !fb.valid || std::abs(cross2(fa.direction, fb.direction)) > config_.merge_angle_sin) return false;
  LineMoments merged = pa.m;
  merged.add(pb.m);
  const LineFit f = fitLine(merged);
  if (!f.valid || f.sigma_px > config_.max_sigma_px) return false;
  // Every end, first projected onto its own line (a chain's last pixels often hook off the edge),
  // close to the union's line: a short piece's own line would be too uncertain to extrapolate.
  const Eigen::Vector2d ends[4] = {fa.project(pa.end[0]), fa.project(pa.end[1]), fb.project(pb.end[0]),
                                   fb.project(pb.end[1])};
  for (const Eigen::Vector2d& e : ends)
    if (f.normalDistance(e) > config_.merge_offset_px) return false;
  const double ta0 = f.along(ends[0]), ta1 = f.along(ends[1]), tb0 = f.along(ends[2]), tb1 = f.along(ends[3]);
  const double gap = std::max(std::min(tb0, tb1) - std::max(ta0, ta1), std::min(ta0, ta1) - std::max(tb0, tb1));
  if (gap > config_.merge_gap_px) return false;
  const double t[4] = {ta0, ta1, tb0, tb1};
  int lo = 0, hi = 0;
  for (int i = 1; i < 4; ++i) {
    if (t[i] < t[lo]) lo = i;
    if (t[i] > t[hi]) hi = i;
  }
  const bool keep_order = ta1 >= ta0;  // p0 -> p1 as piece a ran
  pa.end[0] = ends[keep_order ? lo : hi];
  pa.end[1] = ends[keep_order ? hi : lo];
  pa.m = merged;
  pa.fit = f;
  pb.parent = ra;
  return true;
}

// Pairs of pieces with ends in neighbouring cells of a grid over the end points, each tried once per
// state: a pair whose last tryMerge failed with no merge anywhere since would fail again (tryMerge depends
// only on the two groups' roots and their moments, fits and ends, which only a merge changes), so it is
// not refitted. A pair often meets twice or four times (both ends of each piece).
void SegmentExtractor::mergePieces() {
  const std::size_t cells = std::size_t(grid_w_) * std::size_t(grid_h_);
  auto cellOf = [&](const Eigen::Vector2d& p) {
    const int cx = int((p.x() + cell_px_) / cell_px_), cy = int((p.y() + cell_px_) / cell_px_);
    const int x = cx < 0 ? 0 : (cx >= grid_w_ ? grid_w_ - 1 : cx), y = cy < 0 ? 0 : (cy >= grid_h_ ? grid_h_ - 1 : cy);
    return std::uint32_t(std::size_t(y) * std::size_t(grid_w_) + std::size_t(x));
  };
  const std::size_t ends = pieces_.size() * 2;
  for (std::size_t c = 0; c <= cells; ++c) cell_start_[c] = 0;
  for (std::size_t e = 0; e < ends; ++e) {
    end_cell_[e] = cellOf(pieces_[e / 2].end[e % 2]);
    ++cell_start_[end_cell_[e] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) {
    cell_start_[c + 1] += cell_start_[c];
    cell_next_[c] = cell_start_[c];
  }
  // Fill in order of piece index, so each cell's items ascend; cell_start_[c] ends up at cell c's end.
  for (std::size_t e = 0; e < ends; ++e) cell_items_[cell_start_[end_cell_[e]]++] = std::uint32_t(e);
  for (std::size_t j = 0; j < pieces_.size(); ++j) failed_[j] = 0;
  std::uint64_t merges = 0;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const std::uint64_t tag = std::uint64_t(i + 1) << 32;
    for (int e = 0; e < 2; ++e) {
      const std::size_t c = cellOf(pieces_[i].end[e]);  // this end as merges so far moved it
      const std::size_t cx = c % std::size_t(grid_w_), cy = c / std::size_t(grid_w_);
      for (std::size_t y = (cy > 0 ? cy - 1 : 0); y <= cy + 1 && y < std::size_t(grid_h_); ++y)
        for (std::size_t x = (cx > 0 ? cx - 1 : 0); x <= cx + 1 && x < std::size_t(grid_w_); ++x) {
          const std::size_t cell = y * std::size_t(grid_w_) + x;
          const std::uint32_t end = cell_start_[cell];
          std::uint32_t k = cell_next_[cell];
          while (k < end && cell_items_[k] / 2 <= i) ++k;  // pieces up to i are done for good: skip them once
          cell_next_[cell] = k;
          for (; k < end; ++k) {
            const std::uint32_t j = cell_items_[k] / 2;
            if (failed_[j] == (tag | merges)) continue;
            if (tryMerge(std::int32_t(i), std::int32_t(j)))
              ++merges;
            else
              failed_[j] = tag | merges;
          }
        }
    }
  }
}

Status SegmentExtractor::emitSegments(const EdgeDetector& detector, IVector<LineSegment>& out) {
  Status status = Status::kOk;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (root(std::int32_t(i)) != std::int32_t(i)) continue;
    const Piece& p = pieces_[i];
    const LineFit& f = p.fit;
    if (!f.valid) continue;
    LineSegment s;
    s.p0 = f.project(p.end[0]);
    s.p1 = f.project(p.end[1]);
    if (!checkEdgeLine(detector.edgeMap(), s.p0, s.p1, config_.check)) continue;
    s.direction = (s.p1 - s.p0).normalized();
    s.centroid = f.centroid;
    s.sigma_px = f.sigma_px;
    s.support = int(p.m.n);
    if (out.size() >= std::size_t(config_.max_segments) || !out.push_back(s)) {
      status = Status::kCapacityExceeded;
      break;
    }
  }
  return status;
}

Status SegmentExtractor::extract(const EdgeDetector& detector, IVector<LineSegment>& out) {
  out.clear();
  pieces_.clear();
  if (width_ == 0 || detector.width() != width_ || detector.height() != height_) return Status::kInvalidArgument;
  const Status traced = traceAll(detector);
  mergePieces();
  const Status emitted = emitSegments(detector, out);
  return ok(traced) ? emitted : traced;
}

}  // namespace mapfix
