#pragma once
// Deterministic software rasterizer for the simulator: renders a MeshView with per-triangle
// materials at a camera_T_model pose into an 8-bit image, with a depth buffer carved from an arena
// the caller provides at init(). Triangles are clipped in 3D (near plane and a guard band) before
// projection, so nothing behind the camera is ever drawn. Coverage is decided on fixed-point
// vertex positions with the top-left rule (shared edges are drawn once); depth, shading and
// texture use plain IEEE double arithmetic with FMA contraction off, so the same inputs give the
// same bytes on x86-64, aarch64 and armhf. Lens distortion: the scene is rendered into an
// undistorted (optionally supersampled) canvas and resampled through a per-sample map built once
// in init(). Ground truth is exactly the pose passed to render().
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/model/mesh.hpp"

namespace mapfix {

enum class TextureKind : std::uint8_t {
  kNone = 0,
  kNoise,    // value noise over cells of `scale_m`, smooth (bilinear between cell corners)
  kStripes,  // stripes `scale_m` wide along the face's first in-plane axis
  kTiles,    // square tiles of `scale_m` with dark grout lines and per-tile brightness
};

struct Material {
  std::uint8_t albedo = 180;  // grey level of a fully lit, untextured surface
  TextureKind texture = TextureKind::kNone;
  std::uint8_t contrast = 40;  // texture amplitude in grey levels (before shading)
  double scale_m = 1.0;        // texture period in model units
  std::uint32_t seed = 0;      // varies the noise between materials
};

// Materials beside the shared mesh view (mesh.hpp has no material slot): one index per triangle.
struct MaterialView {
  Span<const std::uint16_t> triangle_material;  // same length as mesh.triangles
  Span<const Material> materials;
};

struct Lighting {
  Eigen::Vector3d to_light_model = Eigen::Vector3d(0.3, -0.5, 0.8);  // toward the sun, model frame
  double ambient = 0.35;  // fraction of albedo seen in shadow
  double diffuse = 0.65;  // fraction added at normal incidence
  std::uint8_t sky = 210;  // background where no triangle is drawn
};

struct RasterConfig {
  Intrinsics intrinsics;  // output image size and lens
  int supersample = 1;    // 1..4 samples per pixel and axis, box-filtered (anti-aliased edges)
  double near_m = 0.05;   // near clipping plane, camera z
  int max_canvas_factor = 3;  // distorted lenses: the canvas is at most this many output sizes
};

struct RenderStats {
  std::uint32_t triangles_in = 0;       // triangles submitted
  std::uint32_t triangles_drawn = 0;    // with at least part inside the clip volume
  std::uint64_t fragments = 0;          // covered canvas samples (before the depth test)
  std::uint64_t depth_passes = 0;       // samples that won the depth test
};

class Rasterizer {
 public:
  // Arena bytes init() needs for `config` (canvas, depth buffer, distortion map).
  static std::size_t arenaBytes(const RasterConfig& config);

  [[nodiscard]] Status init(const RasterConfig& config, Arena& arena);
  bool isValid() const { return valid_; }

  // Renders into `out` (intrinsics' width x height). kInvalidArgument for a bad pose, view size or
  // material index; the image is then untouched.
  [[nodiscard]] Status render(const MeshView& mesh, const MaterialView& materials, const Pose& camera_T_model,
                              const Lighting& lighting, ImageU8 out);

  const RenderStats& stats() const { return stats_; }
  // Inverse depth (1/z, camera frame) of the last render on the canvas grid; 0 where nothing was drawn.
  ImageView<const float> inverseDepth() const { return {depth_, canvas_w_, canvas_h_}; }
  int canvasWidth() const { return canvas_w_; }
  int canvasHeight() const { return canvas_h_; }

  struct CanvasLayout {  // the undistorted pinhole image actually rasterized
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    bool mapped = false;  // true when a per-sample map (lens distortion) is needed
  };
  static CanvasLayout layoutFor(const RasterConfig& config);

 private:
  struct Frame;  // per-render constants (pose, lighting), defined in the .cpp
  struct Face;   // per-triangle constants (plane, shade, material)
  void clear(std::uint8_t sky);
  void drawTriangle(const Frame& frame, const Triangle& tri, const Material& material);
  void fillTriangle(const Face& face, const std::int64_t (*xy)[2]);
  std::uint8_t shadeSample(const Face& face, int x, int y, double inverse_depth) const;
  void resolve(std::uint8_t sky, ImageU8 out) const;
  void buildMap();

  bool valid_ = false;
  RasterConfig config_;
  CanvasLayout layout_;
  int canvas_w_ = 0, canvas_h_ = 0;
  std::uint8_t* canvas_ = nullptr;
  float* depth_ = nullptr;
  std::int32_t* map_ = nullptr;  // canvas index per output sample, -1 outside the canvas
  RenderStats stats_;
};

}  // namespace mapfix
