#include "media/capture_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "capture_writer_test" / name;
  fs::remove_all(dir);
  return dir;
}

cv::Mat TestFrame() {
  cv::Mat m(240, 320, CV_8UC3, cv::Scalar(40, 120, 60));
  cv::rectangle(m, cv::Rect(100, 50, 80, 60), cv::Scalar(0, 0, 255), cv::FILLED);
  return m;
}

CaptureRecord TestRecord() {
  CaptureRecord r;
  r.source = "DJI_0019.MP4";
  r.profile = "paper";
  r.frame_idx = 6;
  r.t = 5 / 29.97;
  r.reason = "ratio_threshold";
  r.box = {100, 50, 180, 110};
  r.conf = 0.83f;
  r.cls = 0;
  r.cls_name = "zebra";
  r.track_id = 3;
  r.pose = Pose::kLeft;
  PoseProbs p{};
  p[static_cast<int>(Pose::kLeft)] = 0.9f;
  p[static_cast<int>(Pose::kFrontLeft)] = 0.1f;
  r.probs = p;
  r.frame_width = 320;
  r.frame_height = 240;
  Telemetry t;
  t.has_gps = true;
  t.lat_deg = -1.2863890;   // south
  t.lon_deg = -36.8172220;  // west (not where Nairobi is, but it tests the refs)
  t.alt_abs_m = 1750.2;
  t.alt_rel_m = 30;
  t.utc = "2023-01-05T10:12:33.123";
  r.telemetry = t;
  r.config_digest = "0123456789abcdef";
  return r;
}

TEST(Exif, DegreesToRationals) {
  EXPECT_EQ(DegreesToExifRational(0.5), "0/1 30/1 0/10000");
  EXPECT_EQ(DegreesToExifRational(37.0123), "37/1 0/1 442800/10000");
  // Rounding that reaches 60 seconds carries into the minutes.
  EXPECT_EQ(DegreesToExifRational(1.99999999999), "2/1 0/1 0/10000");
}

TEST(CaptureWriter, WritesFrameCropAndRecordWithExif) {
  const fs::path dir = FreshDir("sync");
  CaptureWriter w({dir.string()});
  const CaptureRecord rec = TestRecord();
  const CaptureFiles f = w.Write(rec, TestFrame());
  EXPECT_EQ(w.written(), 1);
  EXPECT_EQ(fs::path(f.frame_jpg).filename(), "capture_000006_id3.jpg");
  EXPECT_EQ(fs::path(f.crop_jpg).filename(), "capture_000006_id3_crop.jpg");
  EXPECT_EQ(fs::path(f.json).filename(), "capture_000006_id3.json");

  const cv::Mat full = cv::imread(f.frame_jpg);
  EXPECT_EQ(full.cols, 320);
  EXPECT_EQ(full.rows, 240);
  const cv::Mat crop = cv::imread(f.crop_jpg);
  EXPECT_EQ(crop.cols, 80);
  EXPECT_EQ(crop.rows, 60);
  // The crop is the red box.
  const cv::Vec3b c = crop.at<cv::Vec3b>(30, 40);
  EXPECT_GT(c[2], 200);
  EXPECT_LT(c[1], 60);

  const ExifInfo exif = ReadExif(f.frame_jpg);
  ASSERT_TRUE(exif.has_gps);
  EXPECT_NEAR(exif.lat_deg, -1.2863890, 1e-7);   // S ref
  EXPECT_NEAR(exif.lon_deg, -36.8172220, 1e-7);  // W ref
  ASSERT_TRUE(exif.has_alt);
  EXPECT_NEAR(exif.alt_m, 1750.2, 1e-3);
  EXPECT_EQ(exif.datetime_original, "2023:01:05 10:12:33");

  const Json j = Json::parse(ReadFile(f.json));
  EXPECT_EQ(j["frame"], 6);
  EXPECT_EQ(j["reason"], "ratio_threshold");
  EXPECT_EQ(j["pose"], "left");
  EXPECT_FLOAT_EQ(j["probabilities"]["left"].get<float>(), 0.9f);
  EXPECT_FLOAT_EQ(j["conf"].get<float>(), 0.83f);
  EXPECT_EQ(j["track_id"], 3);
  EXPECT_EQ(j["cls_name"], "zebra");
  EXPECT_EQ(j["box"]["w"], 80);
  EXPECT_EQ(j["config_digest"], "0123456789abcdef");
  EXPECT_DOUBLE_EQ(j["telemetry"]["lat_deg"].get<double>(), -1.286389);
  EXPECT_EQ(j["files"]["crop"], "capture_000006_id3_crop.jpg");

  // Atomic writes leave no temp files behind.
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(CaptureWriter, NorthEastAndRelativeAltitude) {
  const fs::path dir = FreshDir("ne");
  CaptureWriter w({dir.string()});
  CaptureRecord rec = TestRecord();
  rec.telemetry->lat_deg = 0.608123;
  rec.telemetry->lon_deg = 37.012345;
  rec.telemetry->alt_abs_m = 0;  // unknown: EXIF gets the relative altitude
  rec.telemetry->alt_rel_m = 30.5;
  const CaptureFiles f = w.Write(rec, TestFrame());
  const ExifInfo exif = ReadExif(f.frame_jpg);
  EXPECT_NEAR(exif.lat_deg, 0.608123, 1e-7);
  EXPECT_NEAR(exif.lon_deg, 37.012345, 1e-7);
  EXPECT_NEAR(exif.alt_m, 30.5, 1e-3);
}

TEST(CaptureWriter, TelemetryFailingRangeChecksIsLeftOutOfExifAndTheRecordSaysWhy) {
  const fs::path dir = FreshDir("range");
  CaptureWriter w({dir.string()});
  struct Case {
    double lat, lon, alt_abs;
    std::string utc;
    bool gps, alt;
    std::string time;
    Json omitted;
  };
  const std::vector<Case> cases = {
      // sim.origin.lon_deg=1000
      {0.5,
       999.0,
       1750,
       "2023-01-05T10:12:33",
       false,
       false,
       "2023:01:05 10:12:33",
       {{"gps", "lon_deg 999 outside [-180, 180]"}}},
      {0.5,
       37.0,
       1e300,
       "2023-01-05T10:12:33",
       true,
       false,
       "2023:01:05 10:12:33",
       {{"altitude", "alt_abs_m 1e+300 outside [-1000, 20000] m"}}},
      {0.5,
       37.0,
       -5e9,
       "2023-13-45T99:99:00",
       true,
       false,
       "",
       {{"altitude", "alt_abs_m -5000000000 outside [-1000, 20000] m"},
        {"time", "\"2023-13-45T99:99:00\" is not a calendar time"}}},
      // Unknown (an SRT altitude failing its range check): the relative one.
      {0.5, 37.0, std::nan(""), "", true, true, "", Json()},  // no exif_omitted
      {std::nan(""), 37.0, 100, "", false, false, "", {{"gps", "lat_deg is not finite"}}},
  };
  int frame = 100;
  for (const Case& c : cases) {
    CaptureRecord rec = TestRecord();
    rec.frame_idx = ++frame;
    rec.telemetry->lat_deg = c.lat;
    rec.telemetry->lon_deg = c.lon;
    rec.telemetry->alt_abs_m = c.alt_abs;
    rec.telemetry->utc = c.utc;
    const CaptureFiles f = w.Write(rec, TestFrame());
    const ExifInfo exif = ReadExif(f.frame_jpg);
    EXPECT_EQ(exif.has_gps, c.gps) << frame;
    EXPECT_EQ(exif.has_alt, c.alt) << frame;
    if (!c.time.empty()) {
      EXPECT_EQ(exif.datetime_original, c.time) << frame;
    } else {
      // No calendar time from telemetry: the writer's own clock, never the garbage.
      EXPECT_EQ(exif.datetime_original.find("2023:13"), std::string::npos) << frame;
    }
    const std::string text = ReadFile(f.json);
    EXPECT_EQ(text.find("nan"), std::string::npos) << text;  // nlohmann writes null
    const Json j = Json::parse(text);
    EXPECT_EQ(j["telemetry"].value("exif_omitted", Json()), c.omitted)
        << frame << ": " << j["telemetry"];
    EXPECT_EQ(j["telemetry"]["exif_altitude"], !c.alt                  ? "none"
                                               : std::isnan(c.alt_abs) ? "alt_rel_m"
                                                                       : "alt_abs_m")
        << frame;
    // An unknown altitude is left out of the record, not written as 0 or null.
    EXPECT_EQ(j["telemetry"].contains("alt_abs_m"), !std::isnan(c.alt_abs)) << frame;
  }
}

TEST(CaptureWriter, UnknownAltitudesAreLeftOutOfTheRecord) {
  const fs::path dir = FreshDir("noalt");
  CaptureWriter w({dir.string()});
  CaptureRecord rec = TestRecord();
  rec.telemetry->alt_abs_m = std::nan("");
  rec.telemetry->alt_rel_m = std::nan("");
  const CaptureFiles f = w.Write(rec, TestFrame());
  EXPECT_FALSE(ReadExif(f.frame_jpg).has_alt);
  const Json t = Json::parse(ReadFile(f.json))["telemetry"];
  EXPECT_FALSE(t.contains("alt_abs_m")) << t;
  EXPECT_FALSE(t.contains("alt_rel_m")) << t;
  EXPECT_EQ(t["exif_altitude"], "none");
  EXPECT_TRUE(t["lat_deg"].is_number());  // the rest stays
}

TEST(CaptureWriter, NoFrameMeansRecordOnly) {
  const fs::path dir = FreshDir("noframe");
  CaptureWriter w({dir.string()});
  CaptureRecord rec = TestRecord();
  rec.track_id = -1;
  const CaptureFiles f = w.Write(rec, cv::Mat());
  EXPECT_TRUE(f.frame_jpg.empty());
  EXPECT_EQ(fs::path(f.json).filename(), "capture_000006.json");
  EXPECT_TRUE(fs::exists(f.json));
  EXPECT_FALSE(fs::exists(dir / "capture_000006.jpg"));
  EXPECT_TRUE(Json::parse(ReadFile(f.json))["files"]["frame"].is_null());
}

TEST(CaptureWriter, AsyncFlushesEverythingOnDestruction) {
  const fs::path dir = FreshDir("async");
  const cv::Mat frame = TestFrame();
  {
    CaptureWriterOptions o;
    o.dir = dir.string();
    o.async = true;
    o.max_queue = 2;
    CaptureWriter w(o);
    for (int i = 1; i <= 10; ++i) {
      CaptureRecord rec = TestRecord();
      rec.frame_idx = i;
      w.Write(rec, frame);
    }
  }  // destructor drains the queue
  int jsons = 0, jpgs = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") ++jsons;
    if (e.path().extension() == ".jpg") ++jpgs;
  }
  EXPECT_EQ(jsons, 10);
  EXPECT_EQ(jpgs, 20);
  EXPECT_TRUE(ReadExif((dir / "capture_000010_id3.jpg").string()).has_gps);
}

TEST(CaptureWriter, AsyncReportsWriteFailureOnFlush) {
  const fs::path dir = FreshDir("fail");
  fs::create_directories(dir.parent_path());
  WriteFileAtomic(dir.string(), "a file where the folder should be");
  CaptureWriterOptions o;
  o.dir = dir.string();
  o.async = true;
  CaptureWriter w(o);
  w.Write(TestRecord(), TestFrame());
  EXPECT_THROW(w.Flush(), Error);
  EXPECT_EQ(w.written(), 0);
  fs::remove(dir);
}

TEST(Exif, ReadExifOfNonImageIsAnError) {
  const fs::path dir = FreshDir("bad");
  WriteFileAtomic((dir / "x.jpg").string(), "not a jpeg");
  EXPECT_THROW(ReadExif((dir / "x.jpg").string()), Error);
  EXPECT_THROW(WriteExif((dir / "x.jpg").string(), std::nullopt), Error);
}

}  // namespace
}  // namespace doac

namespace doac {
namespace {

TEST(CaptureWriter, RecordCarriesReidentificationFields) {
  CaptureRecord r;
  r.frame_idx = 7;
  r.track_id = 3;
  r.mission_id = "sim-seed9100";
  r.flank = Pose::kRight;
  QualityScore q;
  q.score = 0.42;
  r.quality = q;
  r.animal = AnimalFix{0.29, 36.9, 2.5, 18};
  r.time_utc = "2026-12-16T15:00:00Z";
  r.detector = "yolo11m 1.0";
  const Json j = CaptureWriter::RecordJson(r, {});
  EXPECT_EQ(j["individual"], "sim-seed9100/3");
  EXPECT_EQ(j["mission_id"], "sim-seed9100");
  EXPECT_EQ(j["flank"], "right");
  EXPECT_DOUBLE_EQ(j["quality"]["score"].get<double>(), 0.42);
  EXPECT_DOUBLE_EQ(j["animal"]["uncertainty_m"].get<double>(), 2.5);
  EXPECT_EQ(j["time_utc"], "2026-12-16T15:00:00Z");
  EXPECT_EQ(j["detector"], "yolo11m 1.0");
  // Unknown: null or empty, never made up.
  const Json e = CaptureWriter::RecordJson(CaptureRecord(), {});
  EXPECT_EQ(e["individual"], "");
  EXPECT_TRUE(e["flank"].is_null());
  EXPECT_TRUE(e["quality"].is_null());
  EXPECT_TRUE(e["animal"].is_null());
}

}  // namespace
}  // namespace doac
