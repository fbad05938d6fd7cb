// Tells a MAVLink ground station (QGroundControl, Mission Planner) what the
// mission does: a STATUSTEXT for every mission event (state changes,
// captures, failsafes, operator holds; ui/mission_events.h gives their
// severities), CAMERA_IMAGE_CAPTURED for every capture with the position it
// was taken at and its file name, and a 1 Hz HEARTBEAT so the station lists
// doac as an onboard computer of the vehicle.
//
//   mavlink::UdpLink gcs("udp://127.0.0.1:14550", 1, 191);
//   GcsReporter report([&](const mavlink::Message& m) { gcs.Send(m); });
//   report.OnFrame(frame); ... report.OnCapture(rec, files); ... report.OnEnd(t, "done");
#ifndef DOAC_UI_GCS_REPORTER_H_
#define DOAC_UI_GCS_REPORTER_H_

#include <functional>
#include <string>

#include "mavlink/messages.h"
#include "media/capture_writer.h"
#include "ui/live_frame.h"
#include "ui/mission_events.h"

namespace doac::ui {

class GcsReporter {
 public:
  // `send` is called on the caller's thread and must not block (a UDP send).
  explicit GcsReporter(std::function<void(const mavlink::Message&)> send);

  void OnFrame(const LiveFrame& f);
  void OnCapture(const CaptureRecord& rec, const CaptureFiles& files);
  void OnEnd(double t, const std::string& reason);

 private:
  void Text(const MissionEvent& e);
  void Heartbeat(double t);

  std::function<void(const mavlink::Message&)> send_;
  MissionEventDetector detector_;
  uint16_t chunk_id_ = 0;
  double last_heartbeat_t_ = -1e9;
  uint32_t boot_ms_ = 0;
};

}  // namespace doac::ui

#endif  // DOAC_UI_GCS_REPORTER_H_
