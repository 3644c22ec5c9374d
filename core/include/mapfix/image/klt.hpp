#pragma once
// Pyramidal Lucas-Kanade point tracking (Bouguet's formulation) and Shi-Tomasi corner scores, on
// buffers carved from an arena at init(): texture points for the tracker (ViSP's edge+KLT mode
// tracks the same kind of points on the model faces).
//
// KltTracker keeps two image pyramids (the previous frame and the current one); setFrame() makes
// the current the previous and builds the new current, track() follows a point from the previous
// into the current frame, coarse to fine, from a guess (the tracker projects the point's 3D
// position at the predicted pose, so a fast motion need not be found by the pyramid alone), and
// checks it by tracking back (forward-backward error).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/span.hpp"
#include "mapfix/base/status.hpp"

namespace mapfix {

struct KltConfig {
  int levels = 3;                  // pyramid levels, 1 = the image only
  int window_radius = 4;           // the window is (2 r + 1)^2 pixels, r <= kMaxRadius
  int max_iterations = 10;         // Gauss-Newton steps per level
  double epsilon_px = 0.02;        // stop when a step is shorter
  double min_eigen = 25.0;         // smallest structure-tensor eigenvalue per window pixel (grey^2)
  double max_fb_error_px = 0.5;    // forward-backward disagreement that rejects a track
  double max_residual = 20.0;      // mean absolute grey difference of the final window
  static constexpr int kMaxRadius = 10;
  static constexpr int kMaxLevels = 6;
};

// One image and its half-resolution levels (a [1 2 1] / 4 blur each way, then every other pixel).
class ImagePyramid {
 public:
  static std::size_t requiredBytes(int width, int height, int levels);
  [[nodiscard]] Status init(int width, int height, int levels, Arena& arena);
  void build(ConstImageU8 image);
  int levels() const { return levels_; }
  ConstImageU8 level(int l) const { return level_[l]; }

 private:
  ImageU8 level_[KltConfig::kMaxLevels];
  int levels_ = 0;
};

struct KltTrack {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // in the current frame, level-0 pixels
  double fb_error_px = 0.0;
  double residual = 0.0;  // mean absolute grey difference of the window
};

class KltTracker {
 public:
  static std::size_t requiredBytes(const KltConfig& config, int width, int height);
  [[nodiscard]] Status init(const KltConfig& config, int width, int height, Arena& arena);
  // The current frame becomes the previous one; image (same size as init's) the current one.
  void setFrame(ConstImageU8 image);
  void reset() { frames_ = 0; }
  bool hasPrevious() const { return frames_ >= 2; }
  const KltConfig& config() const { return config_; }
  // The current frame's pyramid (corner selection reads level 0).
  const ImagePyramid& current() const { return pyramid_[current_]; }

  // Follows prev_uv of the previous frame into the current one from guess_uv; false when the
  // window is flat (an edge or no texture), leaves the image, or fails the forward-backward or
  // residual tests. out may hold a partial result on failure.
  bool track(const Eigen::Vector2d& prev_uv, const Eigen::Vector2d& guess_uv, KltTrack* out) const;

 private:
  bool trackOneWay(const ImagePyramid& from, const ImagePyramid& to, const Eigen::Vector2d& uv,
                   const Eigen::Vector2d& guess, Eigen::Vector2d* out, double* residual) const;

  KltConfig config_;
  ImagePyramid pyramid_[2];
  int current_ = 0;
  int frames_ = 0;
};

// Shi-Tomasi score: the smaller eigenvalue of the Sobel structure tensor summed over the
// (2 r + 1)^2 block around (x, y), per block pixel (grey^2, Sobel scaled to a unit step per pixel).
// (x, y) must be at least r + 1 pixels inside the image.
float shiTomasiScore(ConstImageU8 image, int x, int y, int block_radius);

}  // namespace mapfix
