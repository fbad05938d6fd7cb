#include "wildbridge/telemetry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace doac::wildbridge {
namespace {

TEST(ParseTelemetryLine, ReadsTheAppsOwnLine) {
  AppTelemetry t;
  t.lat_deg = -1.2345678, t.lon_deg = 36.5, t.alt_m = 30.25;
  t.vn = 1.5, t.ve = -0.5, t.vd = 0.25;
  t.heading_deg = -90;
  t.gimbal_pitch_deg = -45;
  t.battery_pct = 80;
  t.satellites = 14;
  t.home_lat_deg = -1.2, t.home_lon_deg = 36.4;
  t.home_set = true;
  t.flight_mode = "VIRTUAL_STICK";
  TelemetryRecord r;
  std::string err;
  ASSERT_TRUE(ParseTelemetryLine(AppTelemetryLine(t), &r, &err)) << err;
  EXPECT_FALSE(r.empty);
  ASSERT_TRUE(r.HasPosition());
  EXPECT_NEAR(*r.lat_deg, -1.2345678, 1e-9);
  EXPECT_DOUBLE_EQ(*r.alt_m, 30.25);
  EXPECT_DOUBLE_EQ(*r.vn, 1.5);
  EXPECT_DOUBLE_EQ(*r.vd, 0.25);
  EXPECT_DOUBLE_EQ(*r.heading_deg, -90);
  EXPECT_DOUBLE_EQ(*r.gimbal_pitch_deg, -45);
  EXPECT_EQ(*r.battery_pct, 80);
  EXPECT_EQ(*r.satellites, 14);
  EXPECT_EQ(*r.flight_mode, "VIRTUAL_STICK");
  EXPECT_EQ(*r.manual_override, false);
  EXPECT_TRUE(*r.home_set);
  EXPECT_EQ(*r.drone_name, "drone_1");
}

TEST(ParseTelemetryLine, EmptyObjectMeansNoAircraft) {
  TelemetryRecord r;
  std::string err;
  ASSERT_TRUE(ParseTelemetryLine("{}", &r, &err));
  EXPECT_TRUE(r.empty);
  EXPECT_FALSE(r.HasPosition());
}

TEST(ParseTelemetryLine, NullsAndDefaultsAreUnknownNeverZero) {
  TelemetryRecord r;
  std::string err;
  ASSERT_TRUE(ParseTelemetryLine(
      R"({"location":{"latitude":null,"longitude":36.5,"altitude":10},"speed":{"x":1,"y":null,)"
      R"("z":0},"batteryLevel":-1,"satelliteCount":-1,"zoomRatio":null,"heading":null})",
      &r, &err));
  EXPECT_FALSE(r.lat_deg);
  EXPECT_FALSE(r.HasPosition());
  EXPECT_FALSE(r.vn);  // one null axis: no velocity at all
  EXPECT_FALSE(r.battery_pct);
  EXPECT_FALSE(r.satellites);
  EXPECT_FALSE(r.heading_deg);
  // DJI's 0,0,0 default before a fix is not a position.
  ASSERT_TRUE(ParseTelemetryLine(
      R"({"location":{"latitude":0.0,"longitude":0.0,"altitude":0.0},"homeLocation":)"
      R"({"latitude":0.0,"longitude":0.0}})",
      &r, &err));
  EXPECT_FALSE(r.HasPosition());
  EXPECT_FALSE(r.home_lat_deg);
}

TEST(ParseTelemetryLine, MissingKeysAndWrongTypesAreUnknown) {
  TelemetryRecord r;
  std::string err;
  ASSERT_TRUE(ParseTelemetryLine(
      R"({"droneName":"d","location":{"latitude":"1","longitude":2,"altitude":3},)"
      R"("batteryLevel":55.5,"flightMode":7,"attitude":[1,2,3]})",
      &r, &err));
  EXPECT_FALSE(r.HasPosition());
  EXPECT_FALSE(r.battery_pct);
  EXPECT_FALSE(r.flight_mode);
  EXPECT_FALSE(r.pitch_deg);
  EXPECT_FALSE(r.vn);
  ASSERT_TRUE(
      ParseTelemetryLine(R"({"location":{"latitude":91,"longitude":2,"altitude":3}})", &r, &err));
  EXPECT_FALSE(r.HasPosition());  // out of range
}

TEST(ParseTelemetryLine, NaNAndNonJsonAreRefused) {
  TelemetryRecord r;
  std::string err;
  AppTelemetry t;
  t.lat_deg = 1, t.lon_deg = 2;
  t.alt_m = NAN;  // the app's templates print the bare token
  const std::string line = AppTelemetryLine(t);
  ASSERT_NE(line.find("\"altitude\":NaN"), std::string::npos);
  EXPECT_FALSE(ParseTelemetryLine(line, &r, &err));
  EXPECT_EQ(err, "not JSON");
  EXPECT_FALSE(ParseTelemetryLine("hello", &r, &err));
  EXPECT_FALSE(ParseTelemetryLine("[1,2]", &r, &err));
  EXPECT_EQ(err, "not a JSON object");
  EXPECT_FALSE(ParseTelemetryLine(R"({"droneName":"a"b"})", &r, &err));  // unescaped name
}

TEST(LineSplitter, SplitsAcrossChunksAndDropsCr) {
  LineSplitter s(100);
  std::vector<std::string> lines;
  int over = 0;
  auto on_line = [&](std::string_view l) { lines.emplace_back(l); };
  auto on_over = [&] { ++over; };
  const std::string data = "{\"a\":1}\n{\"b\"";
  s.Feed(data.data(), data.size(), on_line, on_over);
  s.Feed(":2}\r\n\n", 6, on_line, on_over);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "{\"a\":1}");
  EXPECT_EQ(lines[1], "{\"b\":2}");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(over, 0);
}

TEST(LineSplitter, ATenMegabyteLineIsRefusedOnceWithBoundedMemory) {
  LineSplitter s(1 << 20);
  std::vector<std::string> lines;
  int over = 0;
  size_t max_buffered = 0;
  const std::string chunk(64 * 1024, 'x');
  for (size_t sent = 0; sent < 10u * 1024 * 1024; sent += chunk.size()) {
    s.Feed(
        chunk.data(), chunk.size(), [&](std::string_view l) { lines.emplace_back(l); },
        [&] { ++over; });
    max_buffered = std::max(max_buffered, s.buffered());
  }
  const std::string tail = "xyz\n{\"ok\":1}\n";
  s.Feed(
      tail.data(), tail.size(), [&](std::string_view l) { lines.emplace_back(l); },
      [&] { ++over; });
  EXPECT_EQ(over, 1);
  EXPECT_LE(max_buffered, size_t{1} << 20);
  ASSERT_EQ(lines.size(), 1u);  // the line after it is read normally
  EXPECT_EQ(lines[0], "{\"ok\":1}");
}

}  // namespace
}  // namespace doac::wildbridge
