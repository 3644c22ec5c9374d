#pragma once
// Test-side helpers for the Castle-simu check: PGM and pose reading, an edge map (Sobel magnitude
// with non-maximum suppression) and its exact Euclidean distance transform (Felzenszwalb and
// Huttenlocher), so the check depends on no image library.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mapfix::test {

struct GrayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t at(int x, int y) const { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

inline bool readPgm(const std::string& path, GrayImage* image) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int maxval = 0;
  if (!(in >> magic >> image->width >> image->height >> maxval) || magic != "P5" || maxval != 255) return false;
  in.get();
  image->pixels.resize(std::size_t(image->width) * std::size_t(image->height));
  in.read(reinterpret_cast<char*>(image->pixels.data()), std::streamsize(image->pixels.size()));
  return bool(in);
}

inline bool readMatrix4(const std::string& path, Eigen::Matrix4d* m) {
  std::ifstream in(path);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!(in >> (*m)(r, c))) return false;
    }
  }
  return true;
}

// Thin edges: Sobel magnitude above `threshold` that is a local maximum across the edge.
inline std::vector<std::uint8_t> edgeMap(const GrayImage& im, double threshold) {
  const int w = im.width, h = im.height;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  std::vector<Eigen::Vector3d> g(n, Eigen::Vector3d::Zero());  // gx, gy, magnitude
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const auto p = [&](int dx, int dy) { return double(im.at(x + dx, y + dy)); };
      const double sx = p(1, -1) + 2 * p(1, 0) + p(1, 1) - p(-1, -1) - 2 * p(-1, 0) - p(-1, 1);
      const double sy = p(-1, 1) + 2 * p(0, 1) + p(1, 1) - p(-1, -1) - 2 * p(0, -1) - p(1, -1);
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      g[i] = Eigen::Vector3d(sx, sy, std::hypot(sx, sy));
    }
  }
  std::vector<std::uint8_t> edges(n, 0);
  for (int y = 2; y + 2 < h; ++y) {
    for (int x = 2; x + 2 < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (g[i].z() < threshold) continue;
      // Neighbours along the gradient direction, quantized to 8 directions.
      const int dx = int(std::lround(g[i].x() / g[i].z())), dy = int(std::lround(g[i].y() / g[i].z()));
      const std::size_t a = std::size_t(y + dy) * std::size_t(w) + std::size_t(x + dx);
      const std::size_t b = std::size_t(y - dy) * std::size_t(w) + std::size_t(x - dx);
      if (g[i].z() >= g[a].z() && g[i].z() >= g[b].z()) edges[i] = 1;
    }
  }
  return edges;
}

// 1D squared distance transform of f[0..n) into d (Felzenszwalb & Huttenlocher 2012); v and z are
// scratch of n and n + 1 elements.
inline void distance1d(const double* f, int n, double* d, int* v, double* z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    double s = 0;
    while (true) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k]) s = z[k];
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

// Euclidean distance (pixels) from every pixel to the nearest edge pixel.
inline std::vector<double> distanceTransform(const std::vector<std::uint8_t>& edges, int w, int h) {
  std::vector<double> grid(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) grid[i] = edges[i] ? 0.0 : 1e20;
  const std::size_t m = std::size_t(std::max(w, h)) + 2;
  std::vector<double> f(m), d(m), z(m);
  std::vector<int> v(m);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[std::size_t(y)] = grid[std::size_t(y) * std::size_t(w) + std::size_t(x)];
    distance1d(f.data(), h, d.data(), v.data(), z.data());
    for (int y = 0; y < h; ++y) grid[std::size_t(y) * std::size_t(w) + std::size_t(x)] = d[std::size_t(y)];
  }
  for (int y = 0; y < h; ++y) {
    double* row = grid.data() + std::size_t(y) * std::size_t(w);
    distance1d(row, w, d.data(), v.data(), z.data());
    for (int x = 0; x < w; ++x) row[x] = std::sqrt(d[std::size_t(x)]);
  }
  return grid;
}

// Bilinear sample of a distance map.
inline double sampleBilinear(const std::vector<double>& map, int w, int h, double x, double y) {
  x = std::min(std::max(x, 0.0), w - 1.001);
  y = std::min(std::max(y, 0.0), h - 1.001);
  const int x0 = int(x), y0 = int(y);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xx, int yy) { return map[std::size_t(yy) * std::size_t(w) + std::size_t(xx)]; };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace mapfix::test
