#pragma once
// Tiny hand-made scenes for the rasterizer tests (tests may allocate; render() may not).
#include <cstdint>
#include <vector>

#include "mapfix/sim/rasterizer.hpp"

namespace mapfix::test {

struct TinyScene {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Triangle> triangles;
  std::vector<std::uint16_t> triangle_material;
  std::vector<Material> materials;

  std::uint16_t addMaterial(std::uint8_t albedo, TextureKind texture = TextureKind::kNone, double scale_m = 1.0) {
    Material m;
    m.albedo = albedo;
    m.texture = texture;
    m.scale_m = scale_m;
    m.contrast = 60;
    m.seed = std::uint32_t(materials.size() * 7919u);
    materials.push_back(m);
    return std::uint16_t(materials.size() - 1);
  }
  void addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, std::uint16_t m) {
    const std::uint32_t base = std::uint32_t(vertices.size());
    vertices.push_back(a);
    vertices.push_back(b);
    vertices.push_back(c);
    triangles.push_back(Triangle{{base, base + 1, base + 2}, std::uint32_t(triangles.size())});
    triangle_material.push_back(m);
  }
  // Quad a-b-c-d as two triangles sharing the diagonal a-c.
  void addQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
               std::uint16_t m) {
    addTriangle(a, b, c, m);
    addTriangle(a, c, d, m);
  }
  MeshView mesh() const { return MeshView{Span<const Eigen::Vector3d>(vertices), Span<const Triangle>(triangles)}; }
  MaterialView view() const {
    return MaterialView{Span<const std::uint16_t>(triangle_material), Span<const Material>(materials)};
  }
};

// Flat light: every surface shows exactly its albedo (ambient 1, no diffuse term).
inline Lighting flatLight(std::uint8_t sky = 0) {
  Lighting l;
  l.ambient = 1.0;
  l.diffuse = 0.0;
  l.sky = sky;
  return l;
}

inline Intrinsics smallCamera(int w, int h, double f) {
  Intrinsics k;
  k.fx = k.fy = f;
  k.cx = w / 2;
  k.cy = h / 2;
  k.width = w;
  k.height = h;
  return k;
}

// A rasterizer and its arena memory, owned together.
struct RasterHarness {
  std::vector<unsigned char> memory;
  Arena arena;
  Rasterizer raster;
  std::vector<std::uint8_t> pixels;
  Status init(const RasterConfig& config) {
    memory.assign(Rasterizer::arenaBytes(config), 0);
    arena = Arena(memory.data(), memory.size());
    pixels.assign(std::size_t(config.intrinsics.width) * std::size_t(config.intrinsics.height), 0);
    return raster.init(config, arena);
  }
  ImageU8 image(const RasterConfig& config) {
    return ImageU8(pixels.data(), config.intrinsics.width, config.intrinsics.height);
  }
};

}  // namespace mapfix::test
