// Perception traces: what the detector and pose classifier saw in a video,
// one JSON line per processed frame, so a mission can be replayed without
// models (thousands of times faster than running them).
//
//   {"doac_trace": 1, "source": "DJI_0042.MP4", "width": 3840, "height": 2160,
//    "fps": 29.97, "pose_classes": ["front", "front-left", ...],
//    "det_classes": {"0": "zebra", "1": "giraffe"},
//    "precision": {"requested": "auto", "pose": "bf16", "detector": "fp32", ...}}
//   {"frame": 1, "t": 0.0, "detections": [{"xyxy": [x1, y1, x2, y2],
//    "conf": 0.91, "cls": 0, "pose": [p0, ..., p7]}]}
//
// Frames count from 1. "pose" is optional and lists probabilities in the
// header's pose_classes order (a model's own order); in memory doac always
// holds them in its canonical PoseProbs order (core/types.h).
#ifndef DOAC_MEDIA_TRACE_H_
#define DOAC_MEDIA_TRACE_H_

#include <array>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/sanitize.h"
#include "core/types.h"

namespace doac {

// What a trace header may hold (TraceReader refuses the rest): a frame side
// in [kTraceMinSide, kTraceMaxSide] px and a frame rate in [kTraceMinFps,
// kTraceMaxFps]; 0 means unknown for both.
inline constexpr int kTraceMinSide = 16;
inline constexpr int kTraceMaxSide = 16384;
inline constexpr double kTraceMinFps = 0.1;
inline constexpr double kTraceMaxFps = 1000;

struct TraceHeader {
  int version = 1;
  std::string source;  // the video the trace came from; may be empty
  int width = 0, height = 0;
  double fps = 0;
  // Names of the "pose" array entries, in file order. Empty when writing
  // means canonical order (PoseName of 0..7).
  std::vector<std::string> pose_classes;
  std::map<int, std::string> det_classes;  // detector class names by id
  // What precision the models ran in (PrecisionJson, core/precision.h);
  // null when not known (written by hand, or before --precision).
  Json precision;
};

struct TraceFrame {
  int64_t frame = 0;                  // from 1
  double t = 0;                       // seconds
  std::vector<Detection> detections;  // pose in canonical order
};

// Writes a trace line by line; each line is written whole as soon as it is
// written, so an interrupted `doac trace` leaves a valid prefix (and a full
// disk a valid prefix plus an error, see LineWriter). A non-finite value is
// written as null (valid JSON; the reader drops what holds it).
class TraceWriter {
 public:
  // Throws doac::Error when `path` can't be written or the header's
  // pose_classes are not 8 distinct pose names.
  TraceWriter(const std::string& path, const TraceHeader& header);
  void Write(const TraceFrame& frame);
  void Write(int64_t frame, double t, const std::vector<Detection>& detections);
  void Close();
  const TraceHeader& header() const { return header_; }

 private:
  LineWriter out_;
  TraceHeader header_;
  std::array<int, kNumPoses> file_to_canon_{};  // file slot i holds canonical pose [i]
};

// Streams a trace. Every error names the file and line:
//   "run.jsonl:17: detection 2: \"xyxy\" must be 4 numbers".
// Values are checked where they enter (core/sanitize.h): detections with a
// non-finite, inverted or absurd box, a conf outside [0, 1] or a class id
// outside [0, 1e6] are dropped, pose vectors that are not probabilities are
// dropped, a frame time that is non-finite, negative or beyond 1e7 s is
// replaced by (frame - 1) / fps; NaN and Infinity literals (not JSON; older
// doac wrote them) read as non-finite values. A trace is refused (doac::Error
// naming file and line) when its header fps is not in [0.1, 1000] (0 or absent:
// unknown), its width or height is not an integer in [16, 16384] (both 0 or
// absent: unknown, taken from the video) or a frame's time is less than the
// frame's before it (time must not decrease). A last line without its newline that is not JSON is a
// torn write: the frames before it are read, with one warning. What was
// dropped is reported once, at the end of the trace, through `log`
// (default: stderr).
class TraceReader {
 public:
  using Log = std::function<void(const std::string&)>;
  explicit TraceReader(const std::string& path, Log log = {});
  const TraceHeader& header() const { return header_; }
  // Reads the next frame; false at the end of the file. Blank lines are skipped.
  bool Next(TraceFrame* frame);
  const std::string& path() const { return path_; }
  // Values dropped so far (see above).
  int64_t dropped() const { return sanitizer_.dropped(); }
  // True when the trace ended in a torn line (see above).
  bool torn() const { return torn_; }

 private:
  void Warn(const std::string& line) const;

  std::string path_;
  Log log_;
  PerceptionSanitizer sanitizer_;
  bool torn_ = false;
  std::ifstream in_;
  int64_t line_no_ = 0;
  int64_t last_frame_ = 0;
  double last_t_ = 0;  // the time of the frame before
  int64_t frames_read_ = 0;
  TraceHeader header_;
  std::array<int, kNumPoses> file_to_canon_{};
  std::string line_;
};

// Reads a whole trace into memory.
std::vector<TraceFrame> ReadTrace(const std::string& path, TraceHeader* header = nullptr,
                                  TraceReader::Log log = {});

// Header and frame lines as JSON text (what the writer writes); exposed for tests.
std::string TraceHeaderLine(const TraceHeader& header);

}  // namespace doac

#endif  // DOAC_MEDIA_TRACE_H_
