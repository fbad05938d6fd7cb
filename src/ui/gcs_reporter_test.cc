#include "ui/gcs_reporter.h"

#include <gtest/gtest.h>

#include "mavlink/udp.h"

namespace doac::ui {
namespace {

namespace mv = doac::mavlink;

LiveFrame Frame(int64_t k, MissionState s) {
  LiveFrame f;
  f.frame_idx = k;
  f.t = k / 10.0;
  f.out.state = s;
  return f;
}

TEST(GcsReporter, SendsStatusTextForEventsAndImageCapturedForCaptures) {
  std::vector<mv::Message> sent;
  GcsReporter r([&](const mv::Message& m) { sent.push_back(m); });
  r.OnFrame(Frame(1, MissionState::kSearch));
  r.OnFrame(Frame(2, MissionState::kSearch));
  r.OnFrame(Frame(3, MissionState::kApproach));
  CaptureRecord rec;
  rec.frame_idx = 3, rec.t = 0.3, rec.reason = "abs_500x500", rec.track_id = 12;
  rec.pose = Pose::kRight;
  Telemetry t;
  t.has_gps = true, t.lat_deg = 0.5, t.lon_deg = 36.25, t.alt_rel_m = 25;
  rec.telemetry = t;
  r.OnCapture(rec, {"/run/captures/capture_000003_id12.jpg", "", ""});
  LiveFrame fs = Frame(4, MissionState::kApproach);
  fs.failsafe = "return: lost heartbeat for 2.0 s while approaching individual 12 at 8 m";
  r.OnFrame(fs);
  std::vector<std::string> texts;
  std::vector<int> severities;
  int heartbeats = 0;
  const mv::CameraImageCaptured* image = nullptr;
  for (const mv::Message& m : sent) {
    if (auto* s = std::get_if<mv::StatusText>(&m)) {
      texts.push_back(s->text);
      severities.push_back(s->severity);
    }
    if (std::holds_alternative<mv::Heartbeat>(m)) ++heartbeats;
    if (auto* c = std::get_if<mv::CameraImageCaptured>(&m)) image = c;
  }
  EXPECT_EQ(heartbeats, 1);  // 0.4 s of mission
  ASSERT_EQ(texts.size(), 5u);
  EXPECT_EQ(texts[0], "doac: SEARCH");
  EXPECT_EQ(texts[1], "doac: SEARCH -> APPROACH");
  EXPECT_EQ(texts[2], "doac: capture 1 id12 right abs_500x500");
  EXPECT_EQ(severities[2], mv::kSeverityNotice);
  // The long failsafe text goes in two chunks of one id, at critical severity.
  EXPECT_EQ(texts[3] + texts[4], "doac failsafe: " + fs.failsafe);
  EXPECT_EQ(severities[3], mv::kSeverityCritical);
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->image_index, 1);
  EXPECT_EQ(image->lat, 5000000);
  EXPECT_EQ(image->lon, 362500000);
  EXPECT_EQ(image->relative_alt, 25000);
  EXPECT_EQ(image->file_url, "capture_000003_id12.jpg");
}

TEST(GcsReporter, MessagesCrossARealUdpLink) {
  mv::UdpLink station("udp://:0", 255, 190);
  mv::UdpLink doac("udp://127.0.0.1:" + std::to_string(station.local_port()), 1, 191);
  GcsReporter r([&](const mv::Message& m) { doac.Send(m); });
  r.OnFrame(Frame(1, MissionState::kOrient));
  std::vector<mv::Received> got;
  for (int i = 0; i < 20 && got.size() < 2; ++i) {
    for (auto& m : station.Poll(100)) got.push_back(m);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<mv::Heartbeat>(got[0].msg));
  EXPECT_EQ(got[1].frame.sysid, 1);
  EXPECT_EQ(got[1].frame.compid, 191);
  EXPECT_EQ(std::get<mv::StatusText>(got[1].msg).text, "doac: ORIENT");
}

}  // namespace
}  // namespace doac::ui
