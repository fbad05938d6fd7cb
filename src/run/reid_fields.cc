#include "run/reid_fields.h"

#include <ctime>

#include "core/clock.h"

namespace doac {

ReidContext ReidContextFromConfig(const Json& config, const std::string& mission_id,
                                  const std::string& detector) {
  ReidContext c;
  c.mission_id = mission_id;
  c.detector = detector;
  c.camera = CameraFromConfig(config);
  c.position = PositionErrorsFromConfig(config);
  c.quality = QualityConfigFromConfig(config);
  return c;
}

void FillReidFields(const ReidContext& ctx, const CaptureDecision& d, const FrameInput& exposure,
                    const cv::Mat& image, const std::string& now_utc, CaptureRecord* rec) {
  rec->mission_id = ctx.mission_id;
  rec->detector = ctx.detector;
  rec->flank = d.pose;
  const int w = rec->frame_width > 0 ? rec->frame_width : exposure.width;
  const int h = rec->frame_height > 0 ? rec->frame_height : exposure.height;
  // The other animals: every detection but the target's own.
  std::vector<Box> others;
  int own = -1;
  float best = 0.5f;
  for (size_t i = 0; i < exposure.detections.size(); ++i) {
    const float iou = IoU(exposure.detections[i].box, d.box);
    if (iou > best) best = iou, own = static_cast<int>(i);
  }
  for (size_t i = 0; i < exposure.detections.size(); ++i) {
    if (static_cast<int>(i) != own) others.push_back(exposure.detections[i].box);
  }
  rec->quality =
      ScoreCapture(image, d.box, w, h, d.probs[static_cast<int>(d.pose)], others, ctx.quality);
  const std::optional<Telemetry>& tel = rec->telemetry ? rec->telemetry : exposure.telemetry;
  rec->animal.reset();
  if (tel) {
    if (const auto g = LocateOnGround(d.box, w, h, ctx.camera, *tel, ctx.position)) {
      rec->animal = AnimalFix{g->lat_deg, g->lon_deg, g->uncertainty_m, g->range_m};
    }
  }
  rec->time_utc = tel && !tel->utc.empty() ? tel->utc : now_utc;
}

}  // namespace doac
