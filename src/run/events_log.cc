#include "run/events_log.h"

#include <cmath>
#include <cstdio>

namespace doac {
namespace {

// A value; nothing (an empty field, as for any value the row does not have)
// when it is not finite, e.g. a command computed from non-finite telemetry:
// events.csv never holds "nan" or "inf".
void Num(std::string* s, double v) {
  if (!std::isfinite(v)) return;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  s->append(buf);
}

}  // namespace

const std::string& EventsCsvHeader() {
  static const std::string h =
      "frame_idx,state,pose_raw,pose_smooth,bbox_w,bbox_h,min_side,frame_min,x1,y1,x2,y2,"
      "det_conf,det_cls,forward,yaw,capture,capture_reason,track_id,lateral,vertical,latency_ms";
  return h;
}

std::string EventsCsvRow(const FrameInput& f, const ControlOutput& o, double latency_ms) {
  std::string s;
  s.reserve(160);
  s += std::to_string(f.frame_idx);
  s += ',';
  s += StateName(o.state);
  s += ',';
  if (o.has_target && o.pose_raw) s += PoseName(*o.pose_raw);
  s += ',';
  if (o.has_target && o.pose_smooth) s += PoseName(*o.pose_smooth);
  s += ',';
  const Box& b = o.target_box;
  if (o.has_target) {
    Num(&s, b.w());
    s += ',';
    Num(&s, b.h());
    s += ',';
    Num(&s, b.min_side());
  } else {
    s += "0,0,";  // the reference writes bbox_w and bbox_h as 0 without a target
  }
  s += ',';
  s += std::to_string(f.width < f.height ? f.width : f.height);
  s += ',';
  if (o.has_target) {
    Num(&s, b.x1);
    s += ',';
    Num(&s, b.y1);
    s += ',';
    Num(&s, b.x2);
    s += ',';
    Num(&s, b.y2);
    s += ',';
    Num(&s, o.target_conf);
    s += ',';
    s += std::to_string(o.target_cls);
  } else {
    s += ",,,,,";
  }
  s += ',';
  Num(&s, o.cmd.forward);
  s += ',';
  Num(&s, o.cmd.yaw_rate);
  s += ',';
  // Any capture of this frame: the target's, else the first opportunistic one.
  const CaptureDecision* shot =
      o.capture ? &*o.capture : (o.also_captured.empty() ? nullptr : &o.also_captured.front());
  s += shot ? '1' : '0';
  s += ',';
  if (shot) s += shot->reason;
  s += ',';
  if (o.has_target && o.target_track >= 0) s += std::to_string(o.target_track);
  s += ',';
  Num(&s, o.cmd.lateral);
  s += ',';
  Num(&s, o.cmd.vertical);
  s += ',';
  if (latency_ms >= 0) Num(&s, latency_ms);
  return s;
}

EventsLog::EventsLog(const std::string& path) : out_(path, EventsCsvHeader()) {}

void EventsLog::Write(const FrameInput& frame, const ControlOutput& out, double latency_ms) {
  out_.WriteLine(EventsCsvRow(frame, out, latency_ms));
}

}  // namespace doac
