#include "ui/mission_events.h"

#include <algorithm>
#include <cctype>

#include "mavlink/messages.h"

namespace doac::ui {
namespace {

namespace mv = doac::mavlink;

bool Mentions(std::string text, const char* word) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return text.find(word) != std::string::npos;
}

}  // namespace

std::string FailsafeFlags(const std::string& flags, bool* operator_hold) {
  std::string out;
  if (operator_hold) *operator_hold = false;
  size_t start = 0;
  while (start <= flags.size()) {
    size_t end = flags.find('|', start);
    if (end == std::string::npos) end = flags.size();
    const std::string f = flags.substr(start, end - start);
    if (f == "abort") {
      if (operator_hold) *operator_hold = true;
    } else if (!f.empty() && f != "clamp_speed" && f != "clamp_vertical" && f != "clamp_yaw") {
      out += (out.empty() ? "" : "|") + f;
    }
    start = end + 1;
  }
  return out;
}

Json MissionEvent::ToJson() const {
  return Json{
      {"t", t}, {"frame", frame_idx}, {"severity", severity}, {"kind", kind}, {"text", text}};
}

std::vector<MissionEvent> MissionEventDetector::OnFrame(const LiveFrame& f) {
  std::vector<MissionEvent> out;
  frame_idx_ = f.frame_idx;
  auto add = [&](uint8_t severity, const char* kind, const std::string& text) {
    out.push_back({f.t, f.frame_idx, severity, kind, text});
  };
  if (!state_ || *state_ != f.out.state) {
    const std::string from = state_ ? std::string(StateName(*state_)) + " -> " : "";
    add(f.out.state == MissionState::kHold ? mv::kSeverityNotice : mv::kSeverityInfo, "state",
        "doac: " + from + StateName(f.out.state));
    state_ = f.out.state;
  }
  if (f.failsafe != failsafe_) {
    if (f.failsafe.empty()) {
      add(mv::kSeverityInfo, "failsafe", "doac: failsafe cleared");
    } else {
      const bool severe = Mentions(f.failsafe, "land") || Mentions(f.failsafe, "return");
      add(severe ? mv::kSeverityCritical : mv::kSeverityWarning, "failsafe",
          "doac failsafe: " + f.failsafe);
    }
    failsafe_ = f.failsafe;
  }
  if (f.hold != hold_) {
    add(mv::kSeverityNotice, "hold", f.hold ? "doac: operator hold" : "doac: operator resume");
    hold_ = f.hold;
  }
  return out;
}

MissionEvent MissionEventDetector::OnCapture(const CaptureRecord& rec) {
  ++captures_;
  std::string text = "doac: capture " + std::to_string(captures_);
  if (rec.track_id >= 0) text += " id" + std::to_string(rec.track_id);
  if (rec.pose) text += std::string(" ") + PoseName(*rec.pose);
  text += " " + rec.reason;
  return {rec.t, rec.frame_idx, mv::kSeverityNotice, "capture", text};
}

MissionEvent MissionEventDetector::OnEnd(double t, const std::string& reason) {
  return {t, frame_idx_, mv::kSeverityInfo, "end", "doac: mission end (" + reason + ")"};
}

}  // namespace doac::ui
