// One processed frame of a mission as the operator's view receives it: the
// picture (or a way to draw it), what perception and the controller made of
// it, the command the vehicle got and the state of the link.
#ifndef DOAC_UI_LIVE_FRAME_H_
#define DOAC_UI_LIVE_FRAME_H_

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "mission/controller.h"

namespace doac::ui {

// The vehicle link as the operator sees it.
struct LiveLink {
  bool connected = false;
  bool armed = false;
  bool in_control = false;  // offboard / guided
  std::string mode;
};

struct LiveFrame {
  int64_t frame_idx = 0;
  double t = 0;               // mission seconds
  int width = 0, height = 0;  // the frame the detections' pixels refer to
  // The picture, BGR. Shared, not copied: the publisher must not write into
  // it afterwards. May be empty (a replayed trace), then `render` may draw
  // it on demand: the web server calls it at most once, on its own thread,
  // only for frames it shows, so drawing costs the mission nothing.
  cv::Mat image;
  std::function<cv::Mat()> render;
  std::vector<Detection> detections;
  ControlOutput out;                   // the controller's decision
  std::optional<Telemetry> telemetry;  // at exposure
  Command sent;                        // what the vehicle was told (after safety)
  std::string failsafe;                // the active failsafe action and its cause; "" when none
  bool hold = false;                   // the mission is holding on the operator's request
  LiveLink link;
  int64_t frames_dropped = 0;  // frames the loop skipped so far
  double latency_ms = -1;      // frame arrival to command; < 0 unknown
  // The herd roster when the mission loop took it anew this frame
  // (FrameEvent::roster); null otherwise.
  Json roster;
};

}  // namespace doac::ui

#endif  // DOAC_UI_LIVE_FRAME_H_
