#pragma once
// --overlay DIR: one PNG per frame of what the localizer saw and decided, for bring-up by eye
// (docs/LOCALIZATION.md section 5): the frame in grey; the query's vertical lines (Left blue,
// Right magenta); over them the hypothesis's model lines projected at its pose: found ones green
// on a located frame, yellow on a rejected one, expected ones not found red; under them a rejected
// frame's runner-up's expected lines in cyan; a border green (located), yellow (rejected with a
// hypothesis) or red (rejected, no hypothesis).
#include <cstdint>
#include <string>

#include "mapfix/base/image_view.hpp"
#include "mapfix/io/locate_frames.hpp"
#include "mapfix/locate/locate_db.hpp"

namespace mapfix::apps {

// DIR exists (it is made if missing) and takes files: checked before any frame is processed.
bool prepareOverlayDir(const std::string& dir, std::string* error);

// The picture of frame `frame` (its index in the query just located by `locator`); `pose` its
// located pose, nullptr when the frame was rejected.
bool writeLocateOverlay(const std::string& path, ConstImageU8 image, std::uint32_t frame,
                        const io::FrameLocator& locator, const LocateDb& db, const io::LocateOutcome& outcome,
                        const Pose* pose, std::string* error);

}  // namespace mapfix::apps
