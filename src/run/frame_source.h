// Where a mission's frames come from. Every front end feeds the one mission
// loop (run/mission_loop.h) through this interface:
//
//   TraceSource        a perception trace (*.jsonl), optionally its video    replay
//   RecordedSource     a video file through the real models (Perceiver)      replay
//   SimCameraSource    the simulated camera + perception model               sim, SITL
//   LiveSource         a live stream through the models, newest frame only   fly
//
// Each call to Next() is one tick of the mission clock. On a tick where
// perception finished a frame, the source hands it over as an Observation
// whose telemetry was stamped when the frame was exposed (SRT sidecar,
// simulated autopilot, or the vehicle's telemetry at frame arrival).
#ifndef DOAC_RUN_FRAME_SOURCE_H_
#define DOAC_RUN_FRAME_SOURCE_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/types.h"
#include "media/video_source.h"

namespace doac {

// One perceived frame.
struct Observation {
  // Index (from 1), time in the source, size, detections (with poses) and
  // the telemetry at exposure.
  FrameInput frame;
  // Loop clock (FrameSource::Now) when the frame became available to doac:
  // its exposure in simulation, its arrival from the stream in flight, the
  // moment reading began in replay. latency_ms counts from here.
  double available_s = 0;
  double perceived_s = 0;      // loop clock when perception finished with it
  int64_t dropped_before = 0;  // frames the source skipped before this one (live)
  cv::Mat image;               // BGR, when the source has it at no cost (else empty)
};

// The pixels of `box` in `image` (a view, not a copy), clipped to the
// image; empty when nothing of it is inside.
cv::Mat CropOfBox(const cv::Mat& image, const Box& box);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Waits for the next tick. Returns false when the source has ended. Sets
  // `*obs` when a newly perceived frame is ready at this tick, else resets it.
  virtual bool Next(std::optional<Observation>* obs) = 0;
  // The loop clock in seconds: sim time in simulation, monotonic time otherwise.
  virtual double Now() = 0;
  // The image of an earlier frame for a capture (the paper's timeout keeps
  // the best box of the approach); an empty Mat when it is gone or there is
  // none (a trace without its video).
  virtual cv::Mat ImageOf(int64_t frame_idx) = 0;
  // The pixels of frame `frame_idx` inside `box` (the appearance check's
  // crops): the crop of ImageOf, unless a source draws a part of a frame
  // for less (the simulator). Empty when the frame is gone.
  virtual cv::Mat ImageIn(int64_t frame_idx, const Box& box);
  // Detector class names by id (may be empty).
  virtual std::vector<std::string> ClassNames() const = 0;
  // What precision the models ran in (PrecisionJson, core/precision.h): the
  // perceiver's, or a trace header's; null when not known.
  virtual Json Precision() const { return Json(); }
  // Why Next() returned false: "source_end", "video_end", "duration", ...
  virtual std::string EndReason() const { return "source_end"; }
  // Loop clock of the newest video frame received (perceived or not), for
  // the failsafe's video-stall watch; a negative value when the source has
  // no video stream of its own to stall (replay, simulation).
  virtual double LastFrameS() { return -1; }
  // Frames decoded against frames the container declares (recorded video);
  // empty for sources without a container.
  virtual DecodeStats decode_stats() const { return {}; }
};

}  // namespace doac

#endif  // DOAC_RUN_FRAME_SOURCE_H_
