#pragma once
// ViSP 3.5's vpMbGenericTracker on the reference data sets, one frame at a time, so that
// mapfix-bench-visp and mapfix-bench-pipeline (same-run ratios, interleaved frame by frame) set it
// up the same way: the data set's own XML settings, Castle-simu's cube placed as ViSP's regression
// test places it, Castle-simu from its frame-1 truth, mbt/cube from cube.0.pos.
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include <memory>
#include <string>
#include <vector>

namespace mapfix::bench {

struct VispDataset {
  std::string name;                  // "castle" or "cube"
  std::string config, init_pose;     // init_pose: 4x4 text (castle) or ViSP .pos (cube)
  std::vector<std::string> models;
  std::vector<vpHomogeneousMatrix> placements;
  std::string image_pattern;         // printf pattern of one int
  int first = 0, last = 0;
  bool pose_is_pos = false;
};

// "castle" or "cube" under the ViSP-images root; false for another name.
bool vispDataset(const std::string& name, const std::string& root, VispDataset* out);
std::string vispFramePath(const VispDataset& d, int frame);
bool readVispInitPose(const VispDataset& d, vpHomogeneousMatrix* camera_T_model);

class VispTracker {
 public:
  // mode "edge" or "edge+klt"; false with a message.
  bool load(const VispDataset& d, const std::string& mode, std::string* error);
  // False (with ViSP's message on stderr) when ViSP refuses the pose.
  bool start(const vpImage<unsigned char>& image, const vpHomogeneousMatrix& camera_T_model);
  // One vpMbGenericTracker::track(); its wall time in ms, or a negative value when ViSP threw.
  double track(const vpImage<unsigned char>& image);
  vpHomogeneousMatrix pose() const;

 private:
  std::unique_ptr<vpMbGenericTracker> tracker_;
};

}  // namespace mapfix::bench
