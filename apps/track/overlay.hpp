#pragma once
// --overlay: one PNG per frame showing what the tracker saw and decided, for people who would
// rather look than read: the image in grey, extracted segments in blue, matched ones in green,
// the model projected at the reported pose in red (yellow when the frame was only predicted).
#include <string>

#include "mapfix/base/image_view.hpp"
#include "mapfix/track/tracker.hpp"

namespace mapfix::apps {

bool writeOverlay(const std::string& path, ConstImageU8 image, const Tracker& tracker, const TrackOutput& result,
                  std::string* error);

}  // namespace mapfix::apps
