#pragma once
// Why a visible vertical model edge has no query line (MAPFIX_LOCATE_MISSES=1 in `rooms`): per
// missed edge, in the sweep frame where its projection is longest, the grey-level step across it
// in the rendered frame and in the same frame rendered without clutter, the Canny edge pixels on
// it, the image segments along it and what the vertical-line extractor makes of them. Diagnosis
// only (allocates freely).
#include <string>
#include <vector>

#include "mapfix/base/image_view.hpp"
#include "mapfix/geometry/camera.hpp"
#include "mapfix/geometry/pose.hpp"
#include "mapfix/io/locate_frames.hpp"

namespace mapfix::locate_eval {

struct MissFrame {
  ConstImageU8 image;            // as rendered (clutter, lighting)
  ConstImageU8 clean;            // the model alone, same pose and lighting
  Pose truth;                    // camera_T_model
  Eigen::Matrix3d camera_R_level;  // from the AHRS, as the query used it
};

struct MissedEdge {
  Eigen::Vector3d top_model, bottom_model;
};

class MissDiagnosis {
 public:
  bool init(const io::LocateFramesOptions& options, const Intrinsics& k);
  void addSweep(int sweep, const std::vector<MissFrame>& frames, const std::vector<MissedEdge>& edges);
  void print() const;

 private:
  struct Measure;
  Measure measure(const MissFrame& frame, const MissedEdge& edge, int frame_index);
  std::string cause(const Measure& m) const;

  io::LocateFramesOptions options_;
  Camera camera_;
  std::vector<unsigned char> memory_;
  Arena arena_;
  LineFeatureExtractor features_;
  VerticalLineExtractor vertical_;
  std::vector<std::string> rows_, frame_rows_;
  std::vector<std::pair<std::string, int>> counts_;
};

}  // namespace mapfix::locate_eval
