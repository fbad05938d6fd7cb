// Frame sources for replay (recorded missions, no vehicle):
//
//   *.jsonl   a perception trace (media/trace.h): detections without models,
//             thousands of frames a second; capture images come from the
//             video the trace header names, when it is there
//   anything  a video or image folder through the real models (Perceiver)
//
// Both stamp each frame with the telemetry of the video's sidecar (DJI .SRT)
// at that frame, when there is one.
#ifndef DOAC_RUN_RECORDED_SOURCE_H_
#define DOAC_RUN_RECORDED_SOURCE_H_

#include <functional>
#include <memory>
#include <string>

#include "perception/perceiver.h"
#include "run/frame_source.h"

namespace doac {

struct RecordedSourceOptions {
  bool want_images = true;       // open a trace's video for capture images
  PerceptionOptions perception;  // detector_path / pose_path, for videos
  // Test hook: the perceiver for a video instead of MakePerceiver(perception).
  std::function<std::unique_ptr<Perceiver>()> make_perceiver;
  std::function<void(const std::string&)> log;  // warnings (required)
};

// True when `source` is a perception trace (*.jsonl).
bool IsTraceSource(const std::string& source);

// Opens a trace or a video. Throws doac::Error naming the file for bad input.
std::unique_ptr<FrameSource> OpenRecordedSource(const std::string& path,
                                                const RecordedSourceOptions& opts);

}  // namespace doac

#endif  // DOAC_RUN_RECORDED_SOURCE_H_
