#include "run/reid_fields.h"

#include <gtest/gtest.h>

#include "core/clock.h"

namespace doac {
namespace {

TEST(ReidFields, FillsEveryFieldFromTheDecisionAndExposure) {
  const ReidContext ctx = ReidContextFromConfig(Json::object(), "sim-seed7", "sim-detector 1");
  CaptureDecision d;
  d.box = Box{1820, 580, 2020, 1080};  // bottom centre at the image centre
  d.pose = Pose::kRight;
  d.probs.fill(0.0f);
  d.probs[static_cast<int>(Pose::kRight)] = 0.8f;
  d.track_id = 4;
  FrameInput ex;
  ex.width = 3840;
  ex.height = 2160;
  Detection own, other;
  own.box = d.box;
  other.box = Box{1920, 580, 2120, 1080};  // covers half of the target
  ex.detections = {own, other};
  Telemetry tel;
  tel.has_gps = true;
  tel.lat_deg = 0.29;
  tel.lon_deg = 36.9;
  tel.alt_rel_m = 10;
  tel.gimbal_pitch_deg = -45;
  CaptureRecord rec;
  rec.track_id = d.track_id;
  rec.frame_width = 3840;
  rec.frame_height = 2160;
  rec.telemetry = tel;
  FillReidFields(ctx, d, ex, cv::Mat(), "2026-12-16T15:00:00Z", &rec);
  EXPECT_EQ(rec.IndividualKey(), "sim-seed7/4");
  EXPECT_EQ(rec.detector, "sim-detector 1");
  ASSERT_TRUE(rec.flank);
  EXPECT_EQ(*rec.flank, Pose::kRight);
  ASSERT_TRUE(rec.quality);
  EXPECT_NEAR(rec.quality->overlap, 0.5, 1e-6);  // the other animal, not itself
  EXPECT_NEAR(rec.quality->pose, 0.8, 1e-6);
  ASSERT_TRUE(rec.animal);
  EXPECT_NEAR(LatLonDistanceM(0.29, 36.9, rec.animal->lat_deg, rec.animal->lon_deg), 10, 1e-6);
  EXPECT_GT(rec.animal->lat_deg, 0.29);  // heading north: the animal is north
  EXPECT_EQ(rec.time_utc, "2026-12-16T15:00:00Z");
  // Without GPS: no position, never a made-up one.
  rec.telemetry->has_gps = false;
  FillReidFields(ctx, d, ex, cv::Mat(), "", &rec);
  EXPECT_FALSE(rec.animal);
}

TEST(ReidFields, UtcNowIsIso) {
  const std::string s = UtcNowIso();
  ASSERT_EQ(s.size(), 20u);
  EXPECT_EQ(s[4], '-');
  EXPECT_EQ(s[10], 'T');
  EXPECT_EQ(s.back(), 'Z');
}

}  // namespace
}  // namespace doac
