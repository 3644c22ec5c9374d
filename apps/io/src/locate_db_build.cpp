// Database build: viewpoints from the model (facade views, panoramic grid, view sphere), the visible Vertical
// Line Features of each view from the model directly, and the hash tables (docs/LOCALIZATION.md).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numeric>
#include <set>
#include <thread>

#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/io/locate_db.hpp"
#include "mapfix/io/trajectory.hpp"
#include "mapfix/locate/hashing.hpp"
#include "mapfix/locate/query_builder.hpp"
#include "mapfix/model/visible_lines.hpp"

namespace mapfix::io {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kPi = 3.14159265358979323846;

struct ViewSpec {
  ViewKind kind = ViewKind::kPerspective;
  Pose camera_T_model;  // perspective: the view camera; panorama: level camera at the grid point
  std::uint32_t group = 0;
};

struct ViewBuild {
  ViewSpec spec;
  std::vector<DbLine> lines;
  std::vector<DbBasis> bases;                                  // view = 0, filled on merge
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed;  // (key, local basis)
  std::vector<std::uint8_t> series;
};

struct FaceInfo {
  double area = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
};

std::vector<FaceInfo> faceInfo(const SceneData& scene) {
  std::vector<FaceInfo> info(scene.faces.size());
  for (const Triangle& t : scene.triangles) {
    const Eigen::Vector3d& a = scene.vertices[t.v[0]];
    const Eigen::Vector3d& b = scene.vertices[t.v[1]];
    const Eigen::Vector3d& c = scene.vertices[t.v[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    FaceInfo& f = info[t.face];
    f.centroid += area * (a + b + c) / 3.0;
    f.area += area;
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      f.lo = f.lo.cwiseMin(*p);
      f.hi = f.hi.cwiseMax(*p);
    }
  }
  for (FaceInfo& f : info) {
    if (f.area > 0) f.centroid /= f.area;
  }
  return info;
}

// The area-weighted mean azimuth of the walls within 15 deg of `centre`: a peak refined.
double meanWallAzimuth(const std::vector<double>& azimuth, const std::vector<double>& area, double centre) {
  double weight = 0, offset = 0;  // about the centre, so the mean does not wrap
  for (std::size_t i = 0; i < azimuth.size(); ++i) {
    const double d = std::remainder(azimuth[i] - centre, kTwoPi);
    if (area[i] > 0 && std::abs(d) <= 15 * kDeg) weight += area[i], offset += area[i] * d;
  }
  return weight > 0 ? centre + offset / weight : centre;
}

// Peaks of the area-weighted histogram of wall azimuths (level frame), 10-degree bins smoothed.
// on_axes (LocateDbBuildOptions::facade_bins_on_axes): the bins centred on multiples of 10 deg and
// each peak refined to its walls' mean azimuth; otherwise bins from 0 deg, peaks at bin centres.
std::vector<double> wallDirections(const std::vector<double>& azimuth, const std::vector<double>& area,
                                   bool on_axes) {
  constexpr int kBins = 36;
  constexpr double kBin = 10 * kDeg;
  const double shift = on_axes ? 0.5 : 0.0;
  double h[kBins] = {};
  for (std::size_t i = 0; i < azimuth.size(); ++i) {
    if (area[i] <= 0) continue;
    const int b = int(std::floor(azimuth[i] / kBin + shift)) % kBins;
    h[(b + kBins) % kBins] += area[i];
  }
  double s[kBins];
  for (int b = 0; b < kBins; ++b) s[b] = h[b] + 0.5 * (h[(b + 1) % kBins] + h[(b + kBins - 1) % kBins]);
  const double top = *std::max_element(s, s + kBins);
  std::vector<double> peaks;
  for (int b = 0; b < kBins; ++b) {
    if (!(s[b] >= 0.1 * top && s[b] > 0 && s[b] >= s[(b + 1) % kBins] && s[b] > s[(b + kBins - 1) % kBins]))
      continue;
    const double centre = (b + 0.5 - shift) * kBin;
    peaks.push_back(on_axes ? meanWallAzimuth(azimuth, area, centre) : centre);
  }
  return peaks;
}

// The model's dominant horizontal wall directions for the sweep resection's vanishing points: the
// wall faces' directions (their normals turned by 90 deg, modulo 180) in 1-degree bins weighted by
// area; each peak (at least a tenth of the largest, 15 deg from the others) refined to the
// area-weighted mean of its +-3 bins, at most LocateDb::kMaxWallDirections.
std::vector<double> wallAzimuths(const SceneData& scene, UpAxis up_axis) {
  constexpr int kBins = 180, kHalf = 3, kApart = 15;
  const Eigen::Vector3d up = upVector(up_axis);
  const Eigen::Matrix3d level_R_model = levelRModel(up_axis);
  const std::vector<FaceInfo> info = faceInfo(scene);
  std::vector<double> weight(kBins, 0.0), sum(kBins, 0.0);
  for (std::size_t f = 0; f < scene.faces.size(); ++f) {
    const Eigen::Vector3d n = scene.faces[f].normal;
    if (std::abs(n.dot(up)) > 0.1) continue;  // only (near) vertical walls have horizontal edges
    const Eigen::Vector3d l = level_R_model * n;
    const double az = std::fmod(std::atan2(l.y(), l.x()) + 2.5 * kPi, kPi);
    const int b = std::min(kBins - 1, int(az / kPi * kBins));
    weight[b] += info[f].area;
    sum[b] += info[f].area * az;
  }
  const auto window = [&](int b, double* mean) {
    double w = 0.0, s = 0.0;
    for (int k = -kHalf; k <= kHalf; ++k) {
      const int i = b + k, wrapped = (i + kBins) % kBins;
      w += weight[wrapped];
      s += sum[wrapped] + (i < 0 ? -kPi : i >= kBins ? kPi : 0.0) * weight[wrapped];
    }
    if (mean != nullptr) *mean = w > 0.0 ? std::fmod(s / w + kPi, kPi) : 0.0;
    return w;
  };
  std::vector<double> azimuths;
  double top = 0.0;
  while (azimuths.size() < LocateDb::kMaxWallDirections) {
    int best = 0;
    for (int b = 1; b < kBins; ++b) {
      if (window(b, nullptr) > window(best, nullptr)) best = b;
    }
    double mean = 0.0;
    const double w = window(best, &mean);
    if (!(w > 0.0) || w < 0.1 * top) break;
    top = std::max(top, w);
    azimuths.push_back(mean);
    for (int k = -kApart; k <= kApart; ++k)
      weight[(best + k + kBins) % kBins] = sum[(best + k + kBins) % kBins] = 0.0;
  }
  return azimuths;
}

double angleGap(double a, double b) {
  double d = std::fmod(std::abs(a - b), kTwoPi);
  return std::min(d, kTwoPi - d);
}

bool boxesNear(const FaceInfo& a, const FaceInfo& b, double gap) {
  for (int k = 0; k < 3; ++k) {
    if (a.lo[k] > b.hi[k] + gap || b.lo[k] > a.hi[k] + gap) return false;
  }
  return true;
}

std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Camera distance from the target so every vertex of the group fits fill * the field of view.
double fitDistance(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& target,
                   const Pose& look, const Intrinsics& k, double fill) {
  const double tan_x = fill * 0.5 * k.width / k.fx, tan_y = fill * 0.5 * k.height / k.fy;
  double dist = 0.05;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d r = look.rotation * (p - target);
    dist = std::max({dist, std::abs(r.x()) / tan_x - r.z(), std::abs(r.y()) / tan_y - r.z()});
  }
  return dist;
}

void addGroupViews(const SceneData& scene, const std::vector<std::uint32_t>& faces,
                   const std::vector<FaceInfo>& info, const Eigen::Vector3d& outward, std::uint32_t group,
                   const LocateDbBuildOptions& o, std::vector<ViewSpec>* views) {
  const Eigen::Vector3d up = upVector(o.up);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double area = 0;
  std::vector<Eigen::Vector3d> points;
  for (std::uint32_t f : faces) {
    target += info[f].area * info[f].centroid;
    area += info[f].area;
    for (const Triangle& t : scene.triangles) {
      if (t.face == f)
        points.insert(points.end(), {scene.vertices[t.v[0]], scene.vertices[t.v[1]], scene.vertices[t.v[2]]});
    }
  }
  target /= area;
  for (double az : o.facade_azimuths_deg) {
    for (double el : o.facade_elevations_deg) {
      const Eigen::Vector3d h = Eigen::AngleAxisd(az * kDeg, up) * outward;
      const Eigen::Vector3d w = std::cos(el * kDeg) * h + std::sin(el * kDeg) * up;
      const Pose unit = lookAt(target + w, target, up);
      const double dist = fitDistance(points, target, unit, o.intrinsics, o.fill_fraction);
      views->push_back(ViewSpec{ViewKind::kPerspective, lookAt(target + dist * w, target, up), group});
    }
  }
}

void facadeViews(const SceneData& scene, const LocateDbBuildOptions& o, std::vector<ViewSpec>* views) {
  const Eigen::Vector3d up = upVector(o.up);
  const Eigen::Matrix3d level_R_model = levelRModel(o.up);
  const std::vector<FaceInfo> info = faceInfo(scene);
  std::vector<double> azimuth(scene.faces.size(), 0.0), wall_area(scene.faces.size(), 0.0);
  for (std::size_t f = 0; f < scene.faces.size(); ++f) {
    const Eigen::Vector3d n = scene.faces[f].normal;
    if (std::abs(n.dot(up)) > 0.5) continue;  // roofs, floors
    const Eigen::Vector3d l = level_R_model * n;
    azimuth[f] = std::atan2(l.y(), l.x()) + (l.y() < 0 ? kTwoPi : 0.0);
    wall_area[f] = info[f].area;
  }
  std::uint32_t group = 0;
  for (double dir : wallDirections(azimuth, wall_area, o.facade_bins_on_axes)) {
    std::vector<std::uint32_t> members;
    for (std::uint32_t f = 0; f < scene.faces.size(); ++f) {
      if (wall_area[f] > 0 && angleGap(azimuth[f], dir) < 25 * kDeg) members.push_back(f);
    }
    std::vector<std::uint32_t> parent(members.size());
    std::iota(parent.begin(), parent.end(), 0u);
    for (std::uint32_t i = 0; i < members.size(); ++i) {
      for (std::uint32_t j = i + 1; j < members.size(); ++j) {
        if (boxesNear(info[members[i]], info[members[j]], o.group_gap_m))
          parent[findRoot(parent, i)] = findRoot(parent, j);
      }
    }
    const Eigen::Vector3d outward =
        level_R_model.transpose() * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0.0);
    for (std::uint32_t root = 0; root < members.size(); ++root) {
      if (findRoot(parent, root) != root) continue;
      std::vector<std::uint32_t> faces;
      for (std::uint32_t i = 0; i < members.size(); ++i) {
        if (findRoot(parent, i) == root) faces.push_back(members[i]);
      }
      addGroupViews(scene, faces, info, outward, group++, o, views);
    }
  }
}

void gridViews(const SceneData& scene, const LocateDbBuildOptions& o, std::vector<ViewSpec>* views) {
  const Eigen::Matrix3d level_R_model = levelRModel(o.up);
  const Eigen::Matrix3d camera_R_model = cameraRModel(RollPitchYaw{}, o.up);
  std::vector<Eigen::Vector3d> positions = o.grid_positions;
  if (o.grid_spacing_m > 0 && o.grid_positions.empty()) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    for (const Eigen::Vector3d& v : scene.vertices) {
      lo = lo.cwiseMin(level_R_model * v);
      hi = hi.cwiseMax(level_R_model * v);
    }
    const double down = hi.z() - o.grid_height_m;  // NED: the lowest point has the largest down
    for (double n = lo.x() + 0.5 * o.grid_spacing_m; n < hi.x(); n += o.grid_spacing_m) {
      for (double e = lo.y() + 0.5 * o.grid_spacing_m; e < hi.y(); e += o.grid_spacing_m) {
        positions.push_back(level_R_model.transpose() * Eigen::Vector3d(n, e, down));
      }
    }
  }
  std::uint32_t cell = 0;
  for (const Eigen::Vector3d& p : positions) {
    views->push_back(ViewSpec{ViewKind::kPanorama, Pose(camera_R_model, -(camera_R_model * p)), cell++});
  }
}

// The model's objects: vertices joined by triangles (union-find), each object's vertices.
std::vector<std::vector<Eigen::Vector3d>> objects(const SceneData& scene) {
  std::vector<std::uint32_t> parent(scene.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (const Triangle& t : scene.triangles) {
    for (int i = 1; i < 3; ++i) parent[findRoot(parent, t.v[i])] = findRoot(parent, t.v[0]);
  }
  std::vector<std::int32_t> index(scene.vertices.size(), -1);
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const Triangle& t : scene.triangles) {
    for (std::uint32_t v : t.v) {
      const std::uint32_t root = findRoot(parent, v);
      if (index[root] < 0) {
        index[root] = std::int32_t(out.size());
        out.emplace_back();
      }
      out[std::size_t(index[root])].push_back(scene.vertices[v]);
    }
  }
  return out;
}

// View sphere: around every object at most sphere_max_extent_m across, perspective cameras on
// rings (sphere_elevations_deg x every sphere_azimuth_step_deg) look at its bounding-box centre
// from where all of its vertices fill fill_fraction of the view.
void sphereViews(const SceneData& scene, const LocateDbBuildOptions& o, std::vector<ViewSpec>* views) {
  const Eigen::Vector3d up = upVector(o.up);
  const Eigen::Matrix3d level_R_model = levelRModel(o.up);
  const double step = std::max(1.0, o.sphere_azimuth_step_deg);
  std::uint32_t group = 0;
  for (const std::vector<Eigen::Vector3d>& points : objects(scene)) {
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const Eigen::Vector3d& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if ((hi - lo).maxCoeff() > o.sphere_max_extent_m) continue;
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    for (double el : o.sphere_elevations_deg) {
      for (double az = 0.0; az < 360.0 - 1e-9; az += step) {
        const Eigen::Vector3d h =
            level_R_model.transpose() * Eigen::Vector3d(std::cos(az * kDeg), std::sin(az * kDeg), 0.0);
        const Eigen::Vector3d w = std::cos(el * kDeg) * h + std::sin(el * kDeg) * up;
        const double dist =
            fitDistance(points, centre, lookAt(centre + w, centre, up), o.intrinsics, o.fill_fraction);
        views->push_back(ViewSpec{ViewKind::kPerspective, lookAt(centre + dist * w, centre, up), group});
      }
    }
    ++group;
  }
}

DbLine makeLine(const Eigen::Vector2d (&view)[2], const Eigen::Vector3d (&p_model)[2], VlfSide side,
                std::uint32_t edge) {
  const int t = view[0].y() <= view[1].y() ? 0 : 1;
  DbLine l{};
  for (int k = 0; k < 2; ++k) {
    l.top_view[k] = view[t][k];
    l.bottom_view[k] = view[1 - t][k];
  }
  for (int k = 0; k < 3; ++k) {
    l.top_model[k] = p_model[t][k];
    l.bottom_model[k] = p_model[1 - t][k];
  }
  l.side = std::uint32_t(side);
  l.edge = edge;
  return l;
}

// The classes a visible vertical segment can show as: a fold between two visible faces (kMixed)
// is a Left or a Right feature depending on which face the image makes darker, so it is both.
int verticalSides(const VisibleSegment& s, VlfSide (&sides)[2]) {
  if (s.direction != EdgeDirection::kVertical) return 0;
  if (s.side == LineSide::kLeft || s.side == LineSide::kRight) {
    sides[0] = s.side == LineSide::kLeft ? VlfSide::kLeft : VlfSide::kRight;
    return 1;
  }
  sides[0] = VlfSide::kLeft;
  sides[1] = VlfSide::kRight;
  return s.side == LineSide::kMixed ? 2 : 0;
}

// One worker's model-line renderer.
class ViewRenderer {
 public:
  ViewRenderer(const SceneData& scene, const LocateDbBuildOptions& o) : scene_(scene), o_(o) {
    panorama_k_.fx = panorama_k_.fy = 256.0;
    panorama_k_.cx = panorama_k_.cy = 255.5;
    panorama_k_.width = panorama_k_.height = 512;
    config_.up_model = upVector(o.up);
    perspective_.init(o.intrinsics, config_);
    panorama_.init(panorama_k_, config_);
    segments_.resize(16384);
    out_.bind(Span<VisibleSegment>(segments_.data(), segments_.size()));
  }
  void perspectiveLines(const ViewSpec& v, std::vector<DbLine>* lines);
  void panoramaLines(const ViewSpec& v, std::vector<DbLine>* lines);

 private:
  struct Lines {
    std::vector<unsigned char> memory;
    Arena arena;
    VisibleLines lines;
    Camera camera;
    void init(const Intrinsics& k, const VisibleLinesConfig& c) {
      memory.assign(VisibleLines::arenaBytes(k, c), 0);
      arena = Arena(memory.data(), memory.size());
      camera = Camera(k);
      (void)lines.init(camera, c, &arena);
    }
  };
  const SceneData& scene_;
  const LocateDbBuildOptions& o_;
  Intrinsics panorama_k_;
  VisibleLinesConfig config_;
  Lines perspective_, panorama_;
  std::vector<VisibleSegment> segments_;
  ExternalVector<VisibleSegment> out_;
};

void ViewRenderer::perspectiveLines(const ViewSpec& v, std::vector<DbLine>* lines) {
  (void)perspective_.lines.compute(scene_.view(), v.camera_T_model, &out_);
  const Eigen::Matrix3d camera_R_level =
      cameraRLevelHeadingFree(ahrsFromCameraRModel(v.camera_T_model.rotation, o_.up));
  for (const VisibleSegment& s : out_) {
    VlfSide sides[2];
    const int n = verticalSides(s, sides);
    Eigen::Vector2d view[2];
    bool front = true;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d ray = camera_R_level.transpose() * perspective_.camera.unproject(s.uv[k]);
      front = front && inFront(ViewKind::kPerspective, ray);
      view[k] = viewCoordinates(ViewKind::kPerspective, ray);
    }
    if (!front || (view[1] - view[0]).norm() < o_.min_line_length) continue;
    for (int k = 0; k < n; ++k) lines->push_back(makeLine(view, s.p_model, sides[k], s.edge));
  }
  std::sort(lines->begin(), lines->end(), [](const DbLine& a, const DbLine& b) {
    return a.top_view[0] + a.bottom_view[0] < b.top_view[0] + b.bottom_view[0];
  });
}

// Eight level cameras of 90 degrees around the grid point; a vertical edge seen by several is one
// line from its highest to its lowest visible point, placed by azimuth and elevation directly.
void ViewRenderer::panoramaLines(const ViewSpec& v, std::vector<DbLine>* lines) {
  const Eigen::Vector3d centre = v.camera_T_model.originOfInverse();
  const Eigen::Vector3d up = upVector(o_.up);
  const Eigen::Matrix3d level_R_model = levelRModel(o_.up);
  struct Piece {
    Eigen::Vector3d top, bottom;
    VlfSide side;
  };
  std::vector<std::pair<std::uint32_t, Piece>> pieces;
  auto addPiece = [&](const VisibleSegment& s, VlfSide side) {
    const bool first_top = s.p_model[0].dot(up) >= s.p_model[1].dot(up);
    Piece p{s.p_model[first_top ? 0 : 1], s.p_model[first_top ? 1 : 0], side};
    auto it = std::find_if(pieces.begin(), pieces.end(),
                           [&](const auto& q) { return q.first == s.edge && q.second.side == side; });
    if (it == pieces.end()) {
      pieces.push_back({s.edge, p});
      return;
    }
    if (p.top.dot(up) > it->second.top.dot(up)) it->second.top = p.top;
    if (p.bottom.dot(up) < it->second.bottom.dot(up)) it->second.bottom = p.bottom;
  };
  for (int c = 0; c < 8; ++c) {
    const Eigen::Matrix3d R = cameraRModel(RollPitchYaw{0.0, 0.0, c * 45.0 * kDeg}, o_.up);
    (void)panorama_.lines.compute(scene_.view(), Pose(R, -(R * centre)), &out_);
    for (const VisibleSegment& s : out_) {
      VlfSide sides[2];
      const int n = verticalSides(s, sides);
      for (int k = 0; k < n; ++k) addPiece(s, sides[k]);
    }
  }
  for (const auto& [edge, p] : pieces) {
    const Eigen::Vector3d p_model[2] = {p.top, p.bottom};
    Eigen::Vector2d view[2];
    for (int k = 0; k < 2; ++k)
      view[k] = viewCoordinates(ViewKind::kPanorama, level_R_model * (p_model[k] - centre));
    view[1].x() = view[0].x() + std::remainder(view[1].x() - view[0].x(), kTwoPi);
    if (std::abs(view[1].y() - view[0].y()) >= o_.min_line_length)
      lines->push_back(makeLine(view, p_model, p.side, edge));
  }
  std::sort(lines->begin(), lines->end(),
            [](const DbLine& a, const DbLine& b) { return a.top_view[0] < b.top_view[0]; });
}

void hashView(const HashConfig& hash, ViewBuild* b) {
  std::vector<HashLine> h;
  for (const DbLine& l : b->lines) h.push_back(hashLine(l));
  struct Pick {
    double score;
    std::uint16_t a, b;
  };
  std::vector<Pick> picks;
  for (std::size_t i = 0; i < h.size(); ++i) {
    for (std::size_t j = 0; j < h.size(); ++j) {
      if (i != j && isBasisPair(hash, h[i], h[j]))
        picks.push_back(Pick{basisScore(h[i], h[j]), std::uint16_t(i), std::uint16_t(j)});
    }
  }
  std::sort(picks.begin(), picks.end(), [](const Pick& x, const Pick& y) { return x.score > y.score; });
  if (picks.size() > hash.max_bases_per_view) picks.resize(hash.max_bases_per_view);
  for (const Pick& p : picks) {
    Eigen::Matrix3d H;
    if (!basisHomography(h[p.a], h[p.b], &H)) continue;
    const auto local = std::uint32_t(b->bases.size());
    b->bases.push_back(DbBasis{0, p.a, p.b});
    for (std::size_t k = 0; k < h.size(); ++k) {
      if (k == p.a || k == p.b) continue;
      for (const Eigen::Vector2d& pt : {h[k].top, h[k].bottom}) {
        Fixed x = 0, y = 0;
        if (!toCanonical(H, pt, &x, &y)) continue;
        const std::int32_t key = conventionalKey(hash, h[p.a].side, h[p.b].side, h[k].side, x, y);
        if (key >= 0) b->keyed.emplace_back(std::uint32_t(key), local);
      }
    }
  }
  if (b->spec.kind != ViewKind::kPanorama) return;
  b->series.assign(h.size() * 2 * hash.enhanced_bins, 0);
  for (std::size_t i = 0; i < h.size(); ++i)
    enhancedSeries(hash, Span<const HashLine>(h), i, b->series.data() + i * 2 * hash.enhanced_bins);
}

Eigen::Vector3d levelCentre(const ViewSpec& v, UpAxis up) {
  return levelRModel(up) * v.camera_T_model.originOfInverse();
}

bool inTile(const ViewSpec& v, const LocateDbBuildOptions& o) {
  if (o.tile_size_m <= 0) return true;
  const Eigen::Vector3d c = levelCentre(v, o.up);
  const double n0 = o.tile_north * o.tile_size_m - o.tile_margin_m,
               e0 = o.tile_east * o.tile_size_m - o.tile_margin_m;
  const double size = o.tile_size_m + 2 * o.tile_margin_m;
  return c.x() >= n0 && c.x() < n0 + size && c.y() >= e0 && c.y() < e0 + size;
}

void mergeViews(std::vector<ViewBuild>& built, const LocateDbBuildOptions& o, LocateDbData* out) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed;  // (key, global basis)
  for (ViewBuild& b : built) {
    if (b.lines.size() < o.min_view_lines) continue;
    DbView v{};
    const Eigen::Matrix4d m = b.spec.camera_T_model.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) v.camera_T_model[r * 4 + c] = m(r, c);
    }
    v.kind = std::uint32_t(b.spec.kind);
    v.first_line = std::uint32_t(out->lines.size());
    v.line_count = std::uint32_t(b.lines.size());
    v.group = b.spec.group;
    v.first_basis = std::uint32_t(out->bases.size());
    v.basis_count = std::uint32_t(b.bases.size());
    v.first_series = std::uint32_t(out->series.size() / (2 * o.hash.enhanced_bins));
    const auto view = std::uint32_t(out->views.size());
    for (DbBasis basis : b.bases) {
      basis.view = view;
      out->bases.push_back(basis);
    }
    for (const auto& [key, local] : b.keyed) keyed.emplace_back(key, v.first_basis + local);
    out->lines.insert(out->lines.end(), b.lines.begin(), b.lines.end());
    out->series.insert(out->series.end(), b.series.begin(), b.series.end());
    out->views.push_back(v);
  }
  const std::uint32_t keys = conventionalKeyCount(o.hash);
  out->key_offsets.assign(std::size_t(keys) + 1, 0);
  for (const auto& kv : keyed) ++out->key_offsets[kv.first + 1];
  for (std::uint32_t k = 0; k < keys; ++k) out->key_offsets[k + 1] += out->key_offsets[k];
  out->entries.assign(keyed.size(), 0);
  std::vector<std::uint32_t> fill(out->key_offsets.begin(), out->key_offsets.end() - 1);
  for (const auto& kv : keyed) out->entries[fill[kv.first]++] = kv.second;
}

std::vector<ViewSpec> viewSpecs(const SceneData& scene, const LocateDbBuildOptions& o) {
  std::vector<ViewSpec> all;
  if (o.facade) facadeViews(scene, o, &all);
  if (o.grid) gridViews(scene, o, &all);
  if (o.sphere) sphereViews(scene, o, &all);
  return all;
}

// Every view's lines rendered and hashed (at most 65535 lines a view: the 16-bit basis indices), on
// o.threads threads that take the next view as they finish one, each with its own renderer.
std::vector<ViewBuild> buildViews(const SceneData& scene, const LocateDbBuildOptions& o,
                                  const std::vector<ViewSpec>& specs) {
  std::vector<ViewBuild> built(specs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex progress_mutex;
  auto work = [&]() {
    ViewRenderer renderer(scene, o);
    for (std::size_t i = next++; i < specs.size(); i = next++) {
      built[i].spec = specs[i];
      if (specs[i].kind == ViewKind::kPanorama)
        renderer.panoramaLines(specs[i], &built[i].lines);
      else
        renderer.perspectiveLines(specs[i], &built[i].lines);
      if (built[i].lines.size() > 65535) built[i].lines.resize(65535);
      hashView(o.hash, &built[i]);
      const std::size_t d = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        o.progress(d, specs.size());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::max(1, o.threads); ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  return built;
}

// The database's fields that come from the options and the scene, before its views are merged in.
LocateDbData emptyLocateDb(const SceneData& scene, const LocateDbBuildOptions& o) {
  LocateDbData db;
  db.hash = o.hash;
  db.up = o.up;
  db.tile_north = o.tile_north;
  db.tile_east = o.tile_east;
  db.tile_size_m = o.tile_size_m;
  db.wall_azimuth_rad = wallAzimuths(scene, o.up);
  db.map_sigma_m = o.map_sigma_m;
  db.model_edge_count = std::uint32_t(scene.edges.size());
  return db;
}

}  // namespace

std::vector<std::pair<std::int32_t, std::int32_t>> locateDbTiles(const SceneData& scene,
                                                                 const LocateDbBuildOptions& o) {
  std::set<std::pair<std::int32_t, std::int32_t>> tiles;
  if (o.tile_size_m <= 0) return {};
  const double size = o.tile_size_m, margin = std::max(0.0, o.tile_margin_m);
  for (const ViewSpec& v : viewSpecs(scene, o)) {
    const Eigen::Vector3d c = levelCentre(v, o.up);
    // Every tile whose square grown by the margin holds the centre (as inTile() decides).
    for (auto n = std::int32_t(std::floor((c.x() - margin) / size));
         n <= std::int32_t(std::floor((c.x() + margin) / size)); ++n) {
      for (auto e = std::int32_t(std::floor((c.y() - margin) / size));
           e <= std::int32_t(std::floor((c.y() + margin) / size)); ++e)
        tiles.emplace(n, e);
    }
  }
  return {tiles.begin(), tiles.end()};
}

bool buildLocateDb(const SceneData& scene, const LocateDbBuildOptions& o, LocateDbData* out,
                   std::string* error, bool* no_view) {
  if (no_view != nullptr) *no_view = false;
  if (!o.intrinsics.isValid()) {
    *error = "the database camera needs fx, fy, cx, cy and an image size";
    return false;
  }
  std::vector<ViewSpec> specs;
  for (const ViewSpec& v : viewSpecs(scene, o)) {
    if (inTile(v, o)) specs.push_back(v);
  }
  std::vector<ViewBuild> built = buildViews(scene, o, specs);
  *out = emptyLocateDb(scene, o);
  mergeViews(built, o, out);
  if (out->views.empty()) {
    if (no_view != nullptr) *no_view = true;
    *error = "no view of the model shows enough vertical lines (" + std::to_string(specs.size()) +
             " viewpoints tried)";
    return false;
  }
  return true;
}

}  // namespace mapfix::io
