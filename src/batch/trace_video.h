// Perception over one video into a perception trace (media/trace.h): the
// models see every frame `every_n` keeps, while the video is decoded on its
// own thread ahead of them (media/prefetch_source.h) and the detector and
// the pose classifier run as a two-stage pipeline (perception/pipeline.h). A mission replayed from
// the trace (eval/replay.h) sees each kept frame at its real timestamp.
#ifndef DOAC_BATCH_TRACE_VIDEO_H_
#define DOAC_BATCH_TRACE_VIDEO_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "media/video_source.h"
#include "perception/perceiver.h"
#include "perception/pipeline.h"

namespace doac {

struct TraceVideoStats {
  int64_t frames_read = 0;  // source frames decoded (those every_n skipped too)
  int64_t processed = 0;    // frames the models ran on (trace lines)
  int64_t detections = 0;
  int64_t frame_count = -1;  // the source's own frame count (-1 unknown)
  DecodeStats decode;        // frames decoded against those the container declares
  double seconds = 0;
};

struct TraceVideoOptions {
  int every_n = 1;           // run the models on frames 1, 1+N, 1+2N, ...
  int64_t max_frames = 0;    // read at most this many source frames (0 = all)
  int prefetch = 4;          // frames decoded ahead of the models
  PipelineOptions pipeline;  // detector / pose threads
  // The trace header's "source"; default: the source's name().
  std::string source_name;
  // Called after each processed frame with the counts so far; may be empty.
  std::function<void(const TraceVideoStats&)> progress;
  // The perceiver's model files (detector, pose), named by the one line a
  // model failing on a frame ends the trace with (perception/model_error.h).
  std::vector<std::string> model_files;
};

// Writes the trace of `source` (a recorded video or image folder, opened
// with OpenVideoSource) to `trace_path`, decoding it ahead on its own thread.
// Throws doac::Error naming the source when no frame was processed, naming
// the flag when every_n or max_frames is out of range, and, when a model fails
// on a frame, one line naming the video, the frame and the model file
// ("DJI_0042.MP4: frame 7: det.torchscript: forward failed: RuntimeError: boom").
TraceVideoStats TraceVideo(std::unique_ptr<VideoSource> source, Perceiver& perceiver,
                           const std::string& trace_path, const TraceVideoOptions& opts);

}  // namespace doac

#endif  // DOAC_BATCH_TRACE_VIDEO_H_
