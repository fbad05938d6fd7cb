// The one place a capture record is made. Replay, simulation, SITL and live
// flight all call BuildCaptureRecord and hand the result, with the image of
// the same frame, to CaptureWriter (media/capture_writer.h: full frame with
// GPS EXIF, crop, JSON).
//
// The record describes the frame the decision names
// (CaptureDecision::frame_idx), not the frame it fired on: the paper's
// timeout_best_effort keeps the best box of the whole approach, so its time,
// size and telemetry (position, altitude) are that earlier exposure's.
#ifndef DOAC_RUN_CAPTURE_RECORD_H_
#define DOAC_RUN_CAPTURE_RECORD_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/types.h"
#include "media/capture_writer.h"
#include "mission/controller.h"
#include "run/reid_fields.h"

namespace doac {

// What is the same for every capture of one mission.
struct CaptureContext {
  std::string source;                    // video, trace, stream, "sim:seed7", ...
  std::string profile;                   // the controller's Name()
  std::vector<std::string> class_names;  // detector class names by id (may be empty)
  std::string config_digest;             // ConfigDigest of the mission's configuration
  Json precision;                        // the models' precision (FrameSource::Precision)
  ReidContext reid;                      // re-identification fields (run/reid_fields.h)
};

// The record of `decision` taken from `shot`, the frame decision.frame_idx
// names, with that frame's index, time, size and telemetry at exposure, and
// its re-identification fields (FillReidFields; `image` is that frame's
// pixels for the quality score, empty when not at hand).
CaptureRecord BuildCaptureRecord(const CaptureDecision& decision, const FrameInput& shot,
                                 const CaptureContext& ctx, const cv::Mat& image = cv::Mat());

}  // namespace doac

#endif  // DOAC_RUN_CAPTURE_RECORD_H_
