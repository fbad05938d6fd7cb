#include "media/srt.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

// Mavic 2 / Air 2S: one block per frame, FrameCnt, bracketed fields.
constexpr const char* kMavic2 =
    "1\n"
    "00:00:00,000 --> 00:00:00,033\n"
    "<font size=\"28\">FrameCnt: 1, DiffTime: 33ms\n"
    "2023-01-05 10:12:33.123\n"
    "[iso: 100] [shutter: 1/1000.0] [fnum: 280] [ev: 0] [ct: 5500] [color_md: default] "
    "[focal_len: 240] [latitude: 0.608123] [longitude: 37.012345] [rel_alt: 30.000 "
    "abs_alt: 1750.200] </font>\n"
    "\n"
    "2\n"
    "00:00:00,033 --> 00:00:00,067\n"
    "<font size=\"28\">FrameCnt: 2, DiffTime: 34ms\n"
    "2023-01-05 10:12:33.157\n"
    "[iso: 100] [latitude: -0.608200] [longitude: -37.012400] [rel_alt: 30.500 "
    "abs_alt: 1750.700] </font>\n";

// Mini 2: DJI's "longtitude" spelling, spaces before the colons.
constexpr const char* kMini =
    "1\r\n"
    "00:00:00,000 --> 00:00:01,000\r\n"
    "FrameCnt : 1, DiffTime : 1000ms\r\n"
    "2021-06-05 12:00:00,123,456\r\n"
    "[fnum : 2.8] [latitude : 0.6] [longtitude : 37.0] [altitude: 31.5]\r\n";

// Phantom 4: one block per second, GPS(lon,lat,alt) and BAROMETER.
constexpr const char* kPhantom =
    "1\n"
    "00:00:00,000 --> 00:00:01,000\n"
    "HOME(36.9000,0.5000) 2017.08.05 14:11:51\n"
    "GPS(37.0000,0.6000,1750) BAROMETER:30.0\n"
    "ISO:100 Shutter:60 EV:0 Fnum:F2.2\n"
    "\n"
    "2\n"
    "00:00:01,000 --> 00:00:02,000\n"
    "HOME(36.9000,0.5000) 2017.08.05 14:11:52\n"
    "GPS(37.0010,0.6010,1751) BAROMETER:31.0\n";

// Spark / Mavic Air: comma-separated, "GPS (lon, lat, alt)", "H 30m".
constexpr const char* kSpark =
    "1\n"
    "00:00:00,000 --> 00:00:01,000\n"
    "F/2.8, SS 1000, ISO 100, EV 0, GPS (37.0, 0.6, 18), D 10m, H 30m, H.S 0.00m/s, "
    "V.S 0.00m/s\n";

TEST(Srt, Mavic2PerFrameBlocks) {
  const SrtTrack t = SrtTrack::Parse(kMavic2, "m2.SRT");
  ASSERT_EQ(t.entries().size(), 2u);
  const SrtEntry& e = t.entries()[0];
  EXPECT_EQ(e.frame_cnt, 1);
  EXPECT_TRUE(e.telemetry.has_gps);
  EXPECT_DOUBLE_EQ(e.telemetry.lat_deg, 0.608123);
  EXPECT_DOUBLE_EQ(e.telemetry.lon_deg, 37.012345);
  EXPECT_DOUBLE_EQ(e.telemetry.alt_rel_m, 30.0);
  EXPECT_DOUBLE_EQ(e.telemetry.alt_abs_m, 1750.2);
  EXPECT_EQ(e.telemetry.utc, "2023-01-05T10:12:33.123");
  EXPECT_DOUBLE_EQ(t.entries()[1].telemetry.lat_deg, -0.6082);
  EXPECT_DOUBLE_EQ(t.entries()[1].telemetry.lon_deg, -37.0124);
  // Lookup by FrameCnt.
  EXPECT_DOUBLE_EQ(t.AtFrame(2, 30)->alt_rel_m, 30.5);
  EXPECT_DOUBLE_EQ(t.AtFrame(1, 30)->alt_rel_m, 30.0);
  EXPECT_FALSE(t.AtFrame(0, 30).has_value());
}

TEST(Srt, MiniLongtitudeAndCrLf) {
  const SrtTrack t = SrtTrack::Parse(kMini, "mini.srt");
  ASSERT_EQ(t.entries().size(), 1u);
  const Telemetry& tel = t.entries()[0].telemetry;
  EXPECT_TRUE(tel.has_gps);
  EXPECT_DOUBLE_EQ(tel.lat_deg, 0.6);
  EXPECT_DOUBLE_EQ(tel.lon_deg, 37.0);
  EXPECT_DOUBLE_EQ(tel.alt_rel_m, 31.5);
  EXPECT_EQ(tel.utc, "2021-06-05T12:00:00.123");
}

TEST(Srt, PhantomGpsTripleIsLonLatAlt) {
  const SrtTrack t = SrtTrack::Parse(kPhantom, "p4.SRT");
  ASSERT_EQ(t.entries().size(), 2u);
  const Telemetry& a = t.entries()[0].telemetry;
  EXPECT_DOUBLE_EQ(a.lat_deg, 0.6);
  EXPECT_DOUBLE_EQ(a.lon_deg, 37.0);
  EXPECT_DOUBLE_EQ(a.alt_abs_m, 1750);
  EXPECT_DOUBLE_EQ(a.alt_rel_m, 30.0);
  EXPECT_EQ(a.utc, "2017-08-05T14:11:51");
  // One block per second, no FrameCnt: lookup by time. Frame 31 at 30 fps
  // starts at 1.0 s, so it is in the second block; frame 30 is not.
  EXPECT_DOUBLE_EQ(t.AtFrame(30, 30)->alt_rel_m, 30.0);
  EXPECT_DOUBLE_EQ(t.AtFrame(31, 30)->alt_rel_m, 31.0);
  EXPECT_DOUBLE_EQ(t.AtTime(1.5)->lat_deg, 0.601);
  // Past the end: the last block.
  EXPECT_DOUBLE_EQ(t.AtTime(99)->lat_deg, 0.601);
}

TEST(Srt, SparkCommaFormat) {
  const SrtTrack t = SrtTrack::Parse(kSpark, "spark.SRT");
  ASSERT_EQ(t.entries().size(), 1u);
  const Telemetry& a = t.entries()[0].telemetry;
  EXPECT_TRUE(a.has_gps);
  EXPECT_DOUBLE_EQ(a.lat_deg, 0.6);
  EXPECT_DOUBLE_EQ(a.lon_deg, 37.0);
  EXPECT_DOUBLE_EQ(a.alt_rel_m, 30.0);  // H 30m, not D 10m or H.S
  EXPECT_DOUBLE_EQ(a.alt_abs_m, 18.0);
}

TEST(Srt, ZerosBeforeFixAreNoGps) {
  const SrtTrack t = SrtTrack::Parse(
      "1\n00:00:00,000 --> 00:00:00,033\n[latitude: 0.000000] [longitude: 0.000000] "
      "[rel_alt: 0.000 abs_alt: 0.000]\n",
      "nofix.SRT");
  ASSERT_EQ(t.entries().size(), 1u);
  EXPECT_FALSE(t.entries()[0].telemetry.has_gps);
}

TEST(Srt, MalformedTimingNamesFileAndLine) {
  try {
    SrtTrack::Parse("1\n00:00:00,000 -> 00:00:01,000\nGPS(1,2,3)\n", "bad.SRT");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.SRT:2:"), std::string::npos) << e.what();
  }
}

// Abuse (issue 26): these were read as telemetry t 4.4e12 s and -18000 s.
TEST(Srt, RefusesTimesOutOfRangeNamingFileAndLine) {
  for (const std::string timing :
       {"99999999999:00:00,000 --> 99999999999:00:01,000", "-5:00:00,000 --> -5:00:01,000",
        "00:00:00,000 --> 00:61:00,000", "00:00:60,000 --> 00:00:61,000",
        "00:00:00,0000 --> 00:00:01,000", "1000:00:00,000 --> 1000:00:01,000",
        "00:00:00,000 --> +00:00:01,000", "00:00:00,000 --> 00:00:01,000 x"}) {
    try {
      SrtTrack::Parse(
          "1\n00:00:00,000 --> 00:00:00,033\nGPS(1,2,3)\n\n2\n" + timing + "\nGPS(1,2,3)\n",
          "abuse.SRT");
      ADD_FAILURE() << timing << ": expected an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("abuse.SRT:6: \"" + timing.substr(0, 10)),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("hours 0..999"), std::string::npos) << e.what();
    }
  }
  // What SRT writers do write still reads.
  const SrtTrack t = SrtTrack::Parse(
      "1\n999:59:59,999 --> 999:59:59.999\nGPS(1,2,3)\n\n2\n 0:00:01,5 --> 0:00:02,5 \nx\n",
      "ok.SRT");
  ASSERT_EQ(t.entries().size(), 2u);
  EXPECT_DOUBLE_EQ(t.entries()[0].start_s, 1.5);  // sorted by time
  EXPECT_DOUBLE_EQ(t.entries()[1].start_s, 999 * 3600.0 + 59 * 60 + 59.999);
}

TEST(Srt, AFrameCountBeyondRangeIsLeftOutNotConverted) {
  // Found by fuzz/srt_parse_fuzz: FrameCnt 1e30 was converted to int64.
  const SrtTrack t = SrtTrack::Parse(
      "1\n00:00:00,000 --> 00:00:00,033\nFrameCnt: 1111111111111111111111111111111\n", "big.SRT");
  ASSERT_EQ(t.entries().size(), 1u);
  EXPECT_EQ(t.entries()[0].frame_cnt, -1);
  EXPECT_NE(t.rejected().find("FrameCnt outside [0, 1e12]"), std::string::npos) << t.rejected();
}

TEST(Srt, FindsSidecarOrWarns) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "srt_test_sidecar";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string video = (dir / "DJI_0042.MP4").string();
  WriteFileAtomic(video, "not really a video");
  std::string warning;
  EXPECT_FALSE(LoadSidecar(video, &warning).has_value());
  EXPECT_NE(warning.find("DJI_0042.MP4: no .SRT sidecar found"), std::string::npos) << warning;

  WriteFileAtomic((dir / "DJI_0042.SRT").string(), kPhantom);
  ASSERT_TRUE(FindSrtFor(video).has_value());
  EXPECT_EQ(*FindSrtFor(video), (dir / "DJI_0042.SRT").string());
  const auto t = LoadSidecar(video, &warning);
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(warning.empty()) << warning;
  EXPECT_EQ(t->entries().size(), 2u);
  fs::remove_all(dir);
}

TEST(Srt, ValuesFailingRangeChecksAreLeftOutAndCounted) {
  const SrtTrack t = SrtTrack::Parse(
      "1\n00:00:00,000 --> 00:00:00,033\n2023-13-45 99:99:00.000\n"
      "[latitude: 0.6] [longitude: 37.0] [rel_alt: 1e300 abs_alt: -5e9]\n\n"
      "2\n00:00:00,033 --> 00:00:00,067\n2023-01-05 10:12:33.157\n"
      "[latitude: 0.6] [longitude: 370.0] [rel_alt: nan abs_alt: inf]\n\n"
      "3\n00:00:00,067 --> 00:00:00,100\n2024-02-29 23:59:59.000\n"
      "[latitude: 0.6] [longitude: 37.0] [rel_alt: 30.5 abs_alt: -400]\n",
      "bad.SRT");
  ASSERT_EQ(t.entries().size(), 3u);
  const Telemetry& a = t.entries()[0].telemetry;
  EXPECT_TRUE(a.has_gps);                // the position is fine
  EXPECT_TRUE(std::isnan(a.alt_rel_m));  // unknown, not 0 m
  EXPECT_TRUE(std::isnan(a.alt_abs_m));
  EXPECT_EQ(a.utc, "");
  const Telemetry& b = t.entries()[1].telemetry;
  EXPECT_FALSE(b.has_gps);
  EXPECT_EQ(b.utc, "2023-01-05T10:12:33.157");
  const Telemetry& c = t.entries()[2].telemetry;  // a leap day, below sea level: real
  EXPECT_EQ(c.utc, "2024-02-29T23:59:59.000");
  EXPECT_DOUBLE_EQ(c.alt_abs_m, -400);
  EXPECT_DOUBLE_EQ(c.alt_rel_m, 30.5);
  EXPECT_EQ(t.rejected(),
            "6 values failing range checks left out (4 altitude outside [-1000, 20000] m, 1 date "
            "not a calendar time, 1 position outside latitude +-90 / longitude +-180); the first "
            "at line 3");
}

TEST(Srt, Utf16SidecarReads) {
  const std::string utf8 = kMavic2;
  std::string le = "\xFF\xFE", be = "\xFE\xFF";
  for (char c : utf8) {
    le += c;
    le += '\0';
    be += '\0';
    be += c;
  }
  for (const std::string& text : {le, be}) {
    const SrtTrack t = SrtTrack::Parse(text, "utf16.SRT");
    ASSERT_EQ(t.entries().size(), 2u);
    EXPECT_NEAR(t.entries()[1].telemetry.lat_deg, -0.6082, 1e-9);
  }
  try {
    SrtTrack::Parse(le.substr(2), "nobom.SRT");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "nobom.SRT: looks like UTF-16 text without a byte-order mark; save it as UTF-8");
  }
}

TEST(Srt, SidecarWarningNamesValuesLeftOut) {
  const fs::path dir = fs::path(testing::TempDir()) / ("srt_range_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string video = (dir / "DJI_0043.MP4").string();
  WriteFileAtomic((dir / "DJI_0043.SRT").string(),
                  "1\n00:00:00,000 --> 00:00:01,000\nGPS(37.0,0.6,1e300) BAROMETER:30.0\n");
  std::string warning;
  ASSERT_TRUE(LoadSidecar(video, &warning).has_value());
  EXPECT_EQ(warning, (dir / "DJI_0043.SRT").string() +
                         ": 1 value failing range checks left out (1 altitude outside [-1000, "
                         "20000] m); the first at line 3");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace doac
