#pragma once
// Image frames -> localization query -> LocateResult: what mapfix-locate, the evaluation and the
// tracker's automatic start share. Owns the line-feature extractor, the localizer and their
// memory (sized once in init(); locate() itself does not allocate).
//
//   io::LoadedLocateDb db;            io::loadLocateDb("castle.mfxdb", &db, &error);
//   io::FrameLocator locator;         locator.init(db.db, intrinsics_with_size, {}, &error);
//   io::LocateOutcome out;
//   locator.locate({image}, {ahrs}, LocateMethod::kConventional, &out);
//   if (ok(out.result.status)) tracker.start(t_us, out.frame_poses[0], out.result.covariance);
#include <memory>
#include <string>
#include <vector>

#include "mapfix/base/image_view.hpp"
#include "mapfix/geometry/rotation.hpp"
#include "mapfix/image/line_features.hpp"
#include "mapfix/locate/edge_support.hpp"
#include "mapfix/locate/localizer.hpp"
#include "mapfix/locate/plumb_lines.hpp"
#include "mapfix/locate/vertical_lines.hpp"

namespace mapfix::io {

// Where a query's vertical lines come from: the corner-paired Vertical Line Features (seed 7.3.1),
// or gravity-aligned image segments (locate/vertical_lines.hpp: lines that leave the frame or
// miss a corner count too), or both (segment lines only where no corner feature lies).
enum class QueryLineSource : std::uint8_t { kCornerFeatures, kGravitySegments, kBoth };

struct LocateFramesOptions {
  LocalizerConfig localizer;
  LineFeatureConfig features;
  QueryLineSource lines = QueryLineSource::kCornerFeatures;
  VerticalLineConfig vertical_lines;
  // Segment lines only: also the plumb-line scan's faint long verticals (locate/plumb_lines.hpp),
  // joined with the segments by the vertical-line extractor. The tracker's extractor is not affected.
  bool plumb_lines = false;
  PlumbScanConfig plumb;
  double min_line_px = 20.0;         // shorter image features are not used
  double sweep_merge_rad = 0.02;     // lines of overlapping sweep frames closer than this are one
  std::uint32_t max_frames = 64;
  // LocalizerConfig::edge_check_ratio's scorer: the model's visible edges walked along the frame's
  // Canny edges (the line features' own detector). Used only once a scene is attached (useScene).
  EdgeSupportConfig edge_support;
  // LocalizerConfig::min_matched_visible_share's hidden-line test (its own scorer, same memory rule).
  // Without the open-model front-face rule: Castle-simu's right poses see matched tower edges whose
  // only faces turn their backs to the camera (.cao files omit faces nobody sees), and only faces
  // should hide a line here (docs/LOCALIZATION.md section 7 "Outdoor block", session 12).
  EdgeSupportConfig matched_visibility = openModelVisibility();
  static EdgeSupportConfig openModelVisibility() {
    EdgeSupportConfig c;
    c.visible.require_front_face = false;
    return c;
  }
};

struct LocateOutcome {
  LocateResult result;
  std::vector<Pose> frame_poses;  // every frame of the query (located only)
  std::size_t query_lines = 0;
  double features_ms = 0.0;  // line features of all frames
  double locate_ms = 0.0;    // hashing, verification and resection
};

class FrameLocator {
 public:
  FrameLocator();
  ~FrameLocator();
  // `intrinsics` with the frames' width and height. localizer_bytes: the localizer's share of the
  // memory when it must hold more than db needs (a tile set's largest merged set: rebind()).
  bool init(const LocateDb& db, const Intrinsics& intrinsics, const LocateFramesOptions& options,
            std::string* error, std::size_t localizer_bytes = 0);
  // Binds the localizer to another database in the memory init() sized (no allocation); false
  // with *error, the previous database still bound, when that memory is too small for it.
  bool rebind(const LocateDb& db, std::string* error);
  // The model for LocalizerConfig::edge_check_ratio (its edges and faces, the database's frame): a
  // single frame's ambiguous rival is then weighed by the image's edges; and for
  // min_matched_visible_share / report_matched_visibility (the matched lines' hidden-line recheck at
  // the resected pose; the database must be built from this model). Sizes its memory here; the
  // scene must outlive the locator. False with *error when the settings are invalid.
  bool useScene(const SceneView& scene, std::string* error);
  // The localizer's settings init() uses: options.localizer with a clock for its time budget and
  // room for options.max_frames frame poses (size localizer_bytes with these).
  static LocalizerConfig localizerConfig(const LocateFramesOptions& options);
  // One frame (perspective query) or a sweep of frames (panorama query, needs their AHRS yaw
  // differences). ahrs: one per frame (roll and pitch are required: gravity).
  bool locate(const std::vector<ConstImageU8>& frames, const std::vector<RollPitchYaw>& ahrs,
              LocateMethod method, LocateOutcome* out, std::string* error);
  // The query of the last locate() (valid until the next one).
  const LocateQuery& query() const;
  const Localizer& localizer() const;

 private:
  Span<const LineSegment> frameSegments(ConstImageU8 image, const Eigen::Matrix3d& camera_R_level);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace mapfix::io
