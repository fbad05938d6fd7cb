#include "run/capture_record.h"

#include "core/clock.h"

namespace doac {

CaptureRecord BuildCaptureRecord(const CaptureDecision& d, const FrameInput& shot,
                                 const CaptureContext& ctx, const cv::Mat& image) {
  CaptureRecord rec;
  rec.source = ctx.source;
  rec.profile = ctx.profile;
  rec.frame_idx = shot.frame_idx;
  rec.t = shot.t;
  rec.reason = d.reason;
  rec.box = d.box;
  rec.conf = d.conf;
  rec.cls = d.cls;
  if (d.cls >= 0 && d.cls < static_cast<int>(ctx.class_names.size())) {
    rec.cls_name = ctx.class_names[d.cls];
  }
  rec.track_id = d.track_id;
  rec.individual_id = d.individual;
  rec.target = d.target;
  rec.pose = d.pose;
  rec.probs = d.probs;
  rec.frame_width = shot.width;
  rec.frame_height = shot.height;
  rec.telemetry = shot.telemetry;
  rec.config_digest = ctx.config_digest;
  rec.precision = ctx.precision;
  FillReidFields(ctx.reid, d, shot, image, ctx.reid.wall_clock ? UtcNowIso() : "", &rec);
  return rec;
}

}  // namespace doac
