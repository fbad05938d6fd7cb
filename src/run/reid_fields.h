// The re-identification fields of a capture record (issue 13), filled the
// same way by every mission front end (replay, simulator, flight): the
// mission id (with the track id, the individual key), the flank, the
// quality score (media/capture_quality.h) and where the animal stood
// (mission/ground_position.h), plus the exposure time and the detector.
#ifndef DOAC_RUN_REID_FIELDS_H_
#define DOAC_RUN_REID_FIELDS_H_

#include <opencv2/core.hpp>
#include <string>

#include "core/config.h"
#include "core/types.h"
#include "media/capture_quality.h"
#include "media/capture_writer.h"
#include "mission/controller.h"
#include "mission/ground_position.h"

namespace doac {

struct ReidContext {
  // The mission, unique per run: "fly:<UTC start>"; RunMission makes
  // "<source>:<profile>:<config digest>" when empty (replay, simulator).
  std::string mission_id;
  std::string detector;  // detector name and version ("" when unknown)
  // Stamp captures with the system clock when the telemetry has no time
  // (live flight, simulator); recorded video keeps the time it carries.
  bool wall_clock = false;
  CameraConfig camera;
  PositionErrors position;
  QualityConfig quality;
};
// Reads sections camera, mission.position and capture_quality.
ReidContext ReidContextFromConfig(const Json& config, const std::string& mission_id,
                                  const std::string& detector);

// Fills rec->mission_id, flank, quality, animal, time_utc and detector for
// `decision`, seen in `exposure` (its detections give the other animals'
// boxes; its telemetry, or rec->telemetry, the camera's pose) whose pixels
// are `image` (BGR; may be empty). `now_utc` is used as the exposure time
// when the telemetry has none ("" leaves it empty).
void FillReidFields(const ReidContext& ctx, const CaptureDecision& decision,
                    const FrameInput& exposure, const cv::Mat& image, const std::string& now_utc,
                    CaptureRecord* rec);

}  // namespace doac

#endif  // DOAC_RUN_REID_FIELDS_H_
