#include "ui/gcs_reporter.h"

#include <chrono>
#include <cmath>
#include <filesystem>

namespace doac::ui {
namespace {
namespace mv = doac::mavlink;
constexpr uint8_t kMavTypeOnboardController = 18;
}  // namespace

GcsReporter::GcsReporter(std::function<void(const mavlink::Message&)> send)
    : send_(std::move(send)) {}

void GcsReporter::Heartbeat(double t) {
  if (t - last_heartbeat_t_ < 1.0 && t >= last_heartbeat_t_) return;
  last_heartbeat_t_ = t;
  mv::Heartbeat hb;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = mv::kMavAutopilotInvalid;
  hb.system_status = mv::kMavStateActive;
  send_(hb);
}

void GcsReporter::Text(const MissionEvent& e) {
  // A chunked text needs an id of its own; single messages carry 0.
  if (e.text.size() > 50) chunk_id_ = static_cast<uint16_t>(chunk_id_ % 65535 + 1);
  for (const mv::StatusText& m : mv::StatusTextChunks(e.severity, e.text, chunk_id_)) send_(m);
}

void GcsReporter::OnFrame(const LiveFrame& f) {
  boot_ms_ = static_cast<uint32_t>(std::max(0.0, f.t * 1000));
  Heartbeat(f.t);
  for (const MissionEvent& e : detector_.OnFrame(f)) Text(e);
}

void GcsReporter::OnCapture(const CaptureRecord& rec, const CaptureFiles& files) {
  Text(detector_.OnCapture(rec));
  const std::string& file = files.frame_jpg.empty() ? files.json : files.frame_jpg;
  const auto utc_us = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  send_(mv::ImageCapturedMessage(rec.telemetry.value_or(Telemetry{}), detector_.captures(),
                                 std::filesystem::path(file).filename().string(), boot_ms_,
                                 static_cast<uint64_t>(utc_us)));
}

void GcsReporter::OnEnd(double t, const std::string& reason) { Text(detector_.OnEnd(t, reason)); }

}  // namespace doac::ui
