// The live video picture: the frame scaled to at most `max_width` pixels
// with the mission's overlays drawn on it: every detection's box and track
// id, the target's box, its fused pose with a probability bar per pose, and
// the mission state (HOLD and failsafes in red).
#ifndef DOAC_UI_OVERLAY_H_
#define DOAC_UI_OVERLAY_H_

#include <opencv2/core.hpp>

#include "ui/live_frame.h"

namespace doac::ui {

// Draws `f` over `picture` (BGR, any size; an empty one gives a dark canvas
// of the frame's aspect). Never modifies `picture`.
cv::Mat DrawOverlay(const LiveFrame& f, const cv::Mat& picture, int max_width);

}  // namespace doac::ui

#endif  // DOAC_UI_OVERLAY_H_
