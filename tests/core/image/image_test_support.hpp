#pragma once
// Small helpers for the image tests: an owning grey image, a PGM reader (the io layer's image
// files are someone else's work in progress), an anti-aliased polygon renderer with blur and noise,
// and checksums of pipeline outputs for the cross-architecture test vectors.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "mapfix/base/image_view.hpp"
#include "mapfix/image/line_features.hpp"

namespace mapfix::test {

struct GreyImage {
  int width = 0, height = 0, stride = 0;
  std::vector<std::uint8_t> pixels;
  GreyImage() = default;
  GreyImage(int w, int h, std::uint8_t value, int extra_stride = 0)
      : width(w), height(h), stride(w + extra_stride), pixels(std::size_t(w + extra_stride) * std::size_t(h), value) {}
  std::uint8_t& at(int x, int y) { return pixels[std::size_t(y) * std::size_t(stride) + std::size_t(x)]; }
  ConstImageU8 view() const { return ConstImageU8(pixels.data(), width, height, stride); }
};

// Binary PGM (P5, maxval 255). Returns false on anything else.
inline bool readPgm(const std::string& path, GreyImage* out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  int w = 0, h = 0, maxval = 0;
  const bool header = std::fscanf(f, "P5 %d %d %d", &w, &h, &maxval) == 3 && maxval == 255 && w > 0 && h > 0;
  bool good = header && std::fgetc(f) != EOF;
  if (good) {
    *out = GreyImage(w, h, 0);
    good = std::fread(out->pixels.data(), 1, out->pixels.size(), f) == out->pixels.size();
  }
  std::fclose(f);
  return good;
}

struct Polygon {
  std::vector<Eigen::Vector2d> vertices;  // any orientation, simple polygon
  double grey = 200.0;
};

inline bool insidePolygon(const std::vector<Eigen::Vector2d>& v, double x, double y) {
  bool in = false;  // even-odd crossing test
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > y) != (v[j].y() > y) &&
        x < (v[j].x() - v[i].x()) * (y - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x())
      in = !in;
  }
  return in;
}

// Deterministic generator (no std distributions, so every platform draws the same numbers).
struct Lcg {
  std::uint64_t state;
  explicit Lcg(std::uint64_t seed) : state(seed * 2862933555777941757ull + 3037000493ull) {}
  std::uint32_t next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return std::uint32_t(state >> 33);
  }
  double uniform() { return (next() + 0.5) / 2147483648.0; }
  double gaussian() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform()); }
};

struct RenderOptions {
  double background = 60.0;
  int supersample = 4;        // per axis: anti-aliasing by area coverage
  double blur_sigma_px = 0.0; // Gaussian optical blur after rendering
  double noise_sigma = 0.0;   // additive Gaussian noise, grey levels
  std::uint64_t seed = 1;
  int extra_stride = 0;
};

// Pixel (x, y) covers [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5] (centres at integers). Later polygons
// are painted over earlier ones.
inline GreyImage renderPolygons(int w, int h, const std::vector<Polygon>& polygons, const RenderOptions& o) {
  std::vector<double> img(std::size_t(w) * std::size_t(h), o.background);
  const int s = o.supersample;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0.0;
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i) {
          const double px = x - 0.5 + (i + 0.5) / s, py = y - 0.5 + (j + 0.5) / s;
          double v = o.background;
          for (const Polygon& p : polygons)
            if (insidePolygon(p.vertices, px, py)) v = p.grey;
          sum += v;
        }
      img[std::size_t(y) * std::size_t(w) + std::size_t(x)] = sum / (s * s);
    }
  if (o.blur_sigma_px > 0.0) {
    const int r = int(std::ceil(3.0 * o.blur_sigma_px));
    std::vector<double> k(std::size_t(2 * r + 1)), tmp(img.size());
    double ks = 0.0;
    for (int i = -r; i <= r; ++i) ks += k[std::size_t(i + r)] = std::exp(-0.5 * i * i / (o.blur_sigma_px * o.blur_sigma_px));
    for (double& v : k) v /= ks;
    auto clampi = [](int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); };
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double a = 0.0;
        for (int i = -r; i <= r; ++i) a += k[std::size_t(i + r)] * img[std::size_t(y) * std::size_t(w) + std::size_t(clampi(x + i, w))];
        tmp[std::size_t(y) * std::size_t(w) + std::size_t(x)] = a;
      }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double a = 0.0;
        for (int i = -r; i <= r; ++i) a += k[std::size_t(i + r)] * tmp[std::size_t(clampi(y + i, h)) * std::size_t(w) + std::size_t(x)];
        img[std::size_t(y) * std::size_t(w) + std::size_t(x)] = a;
      }
  }
  GreyImage out(w, h, 0, o.extra_stride);
  Lcg rng(o.seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = img[std::size_t(y) * std::size_t(w) + std::size_t(x)] + (o.noise_sigma > 0.0 ? o.noise_sigma * rng.gaussian() : 0.0);
      v = std::floor(v + 0.5);
      out.at(x, y) = std::uint8_t(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v));
    }
  return out;
}

inline Polygon rectangle(double x0, double y0, double x1, double y1, double grey) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, grey};
}

inline Polygon rotatedRectangle(Eigen::Vector2d centre, double half_w, double half_h, double angle_rad, double grey) {
  const Eigen::Vector2d u(std::cos(angle_rad), std::sin(angle_rad)), v(-u.y(), u.x());
  return Polygon{{centre - half_w * u - half_h * v, centre + half_w * u - half_h * v, centre + half_w * u + half_h * v,
                  centre - half_w * u + half_h * v},
                 grey};
}

// FNV-1a, for the test vectors.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void byte(std::uint8_t b) {
    h ^= b;
    h *= 1099511628211ull;
  }
  void i64(std::int64_t v) {
    for (int i = 0; i < 8; ++i) byte(std::uint8_t(std::uint64_t(v) >> (8 * i)));
  }
  void point(const Eigen::Vector2d& p) {  // quantized to 1/1024 px
    i64(std::int64_t(std::floor(p.x() * 1024.0 + 0.5)));
    i64(std::int64_t(std::floor(p.y() * 1024.0 + 0.5)));
  }
};

inline std::uint64_t edgeChecksum(const EdgeDetector& d) {
  Fnv f;
  for (int y = 0; y < d.height(); ++y)
    for (int x = 0; x < d.width(); ++x) f.byte(std::uint8_t(d.edgeMap().at(x, y) & (edge_code::kMask | 0x0c)));
  return f.h;
}

inline std::uint64_t featureChecksum(const LineFeatureExtractor& e) {
  Fnv f;
  for (const LineSegment& s : e.segments()) {
    f.point(s.p0);
    f.point(s.p1);
    f.i64(std::int64_t(std::floor(s.sigma_px * 1024.0 + 0.5)));
  }
  for (const Corner& c : e.corners()) {
    f.point(c.point);
    f.byte(std::uint8_t(c.type));
  }
  for (const LineFeature& l : e.features()) {
    f.point(l.p0);
    f.point(l.p1);
    f.byte(std::uint8_t(l.kind));
  }
  return f.h;
}

// An extractor with its arena memory (the test owns the heap block, as an app would at start-up).
struct ExtractorFixture {
  std::vector<std::uint8_t> memory;
  Arena arena;
  LineFeatureExtractor extractor;
  Status init_status = Status::kInvalidArgument;
  ExtractorFixture(int w, int h, const LineFeatureConfig& config = LineFeatureConfig())
      : memory(LineFeatureExtractor::requiredBytes(config, w, h)), arena(memory.data(), memory.size()) {
    init_status = extractor.init(config, w, h, arena);
  }
};

}  // namespace mapfix::test
