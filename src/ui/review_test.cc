#include "ui/review.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "media/capture_writer.h"
#include "ui/test_util.h"

namespace doac::ui {
namespace {

namespace fs = std::filesystem;

const char* kHeader =
    "frame_idx,state,pose_raw,pose_smooth,bbox_w,bbox_h,min_side,frame_min,x1,y1,x2,y2,det_conf,"
    "det_cls,forward,yaw,capture,capture_reason,track_id,lateral,vertical,latency_ms";

std::string Row(int f, const char* state, double forward, int capture = 0) {
  return std::to_string(f) + "," + state + ",left,left,100,80,80,360,1,2,101,82,0.9,0," +
         std::to_string(forward) + ",0.1," + std::to_string(capture) + "," +
         (capture ? "ratio_threshold" : "") + ",3,0,0,";
}

// A small mission folder: 6 frames, one capture written by CaptureWriter,
// one failsafe row.
std::string MakeRun(const std::string& root, const std::string& name) {
  const std::string dir = root + "/" + name;
  std::string ev = std::string(kHeader) + "\n";
  ev += Row(1, "SEARCH", 0) + "\n" + Row(2, "SEARCH", 0) + "\n" + Row(3, "APPROACH", 1) + "\n";
  ev += Row(4, "APPROACH", 1) + "\n" + Row(5, "CAPTURE", 0, 1) + "\n" + Row(6, "DONE", 0) + "\n";
  ev += Row(9, "DONE", 0) + "\n";  // frames 7 and 8: the operator held (no controller step)
  WriteFileAtomic(dir + "/events.csv", ev);
  WriteFileAtomic(dir + "/safety.csv",
                  "t_s,frame_idx,flags,forward,lateral,vertical,yaw_rate\n"
                  "0.130,4,clamp_speed|stale_perception,0,0,0,0\n"
                  "0.230,7,abort,0,0,0,0\n0.260,8,abort,0,0,0,0\n");
  CaptureWriterOptions wo;
  wo.dir = dir + "/captures";
  CaptureWriter w(wo);
  CaptureRecord rec;
  rec.source = "clip</script><b>x";  // must not break out of the page's script
  rec.frame_idx = 5;
  rec.t = 4.0 / 30;
  rec.reason = "ratio_threshold";
  rec.box = {10, 10, 60, 50};
  rec.track_id = 3;
  rec.pose = Pose::kLeft;
  PoseProbs p{};
  p[static_cast<int>(Pose::kLeft)] = 0.9f;
  rec.probs = p;
  rec.frame_width = 160, rec.frame_height = 90;
  Telemetry t;
  t.has_local = true;
  t.north_m = 12, t.east_m = -4;
  t.has_gps = true;
  t.lat_deg = 1.0, t.lon_deg = 36.0;
  rec.telemetry = t;
  const CaptureFiles files = w.Write(rec, cv::Mat(90, 160, CV_8UC3, cv::Scalar(30, 90, 150)));
  // The animal's ground position as issue 13's records carry it: 20 m north.
  Json j = Json::parse(ReadFile(files.json));
  j["animal"] = {{"lat_deg", 1.0 + 20 / 6371008.8 * 180 / M_PI}, {"lon_deg", 36.0}};
  WriteFileAtomic(files.json, j.dump());
  return dir;
}

TEST(Review, ReadsTimelineEventsCapturesAndPlan) {
  const std::string root = testing_util::ScratchDir();
  const std::string run = MakeRun(root, "sim");
  const Json d = ReviewData(run, root);
  ASSERT_EQ(d["missions"].size(), 1u);
  const Json& m = d["missions"][0];
  EXPECT_EQ(m["frames"], 7);
  EXPECT_NEAR(m["fps"].get<double>(), 30.0, 1e-6);
  EXPECT_EQ(m["states"], Json::parse(R"([[1,2,"SEARCH"],[3,4,"APPROACH"],[5,5,"CAPTURE"],)"
                                     R"([6,6,"DONE"],[7,8,"HOLD"],[9,9,"DONE"]])"));
  EXPECT_EQ(m["commands"]["forward"], Json::parse("[0,0,1,1,0,0,0]"));
  std::vector<std::string> texts;
  for (const Json& e : m["events"]) texts.push_back(e["text"]);
  const std::vector<std::string> want = {"doac: SEARCH",
                                         "doac: SEARCH -> APPROACH",
                                         "doac failsafe: stale_perception",
                                         "doac: APPROACH -> CAPTURE",
                                         "doac: failsafe cleared",
                                         "doac: capture 1 id3 left ratio_threshold",
                                         "doac: CAPTURE -> DONE",
                                         "doac: DONE -> HOLD",
                                         "doac: operator hold",
                                         "doac: HOLD -> DONE",
                                         "doac: operator resume"};
  EXPECT_EQ(texts, want);
  ASSERT_EQ(d["captures"].size(), 1u);
  const Json& c = d["captures"][0];
  EXPECT_EQ(c["reason"], "ratio_threshold");
  EXPECT_NEAR(c["probabilities"]["left"].get<double>(), 0.9, 1e-6);
  const std::string crop = c["files"]["crop"];
  EXPECT_EQ(c["links"][crop].get<std::string>().rfind("data:image/jpeg;base64,/9j/", 0), 0u);
  EXPECT_EQ(c["links"][c["files"]["frame"].get<std::string>()],
            "sim/captures/capture_000005_id3.jpg");
  EXPECT_EQ(m["plan"]["pins"][0]["n"], 12.0);
  EXPECT_EQ(m["plan"]["pins"][0]["e"], -4.0);
  EXPECT_NEAR(m["plan"]["pins"][0]["animal"]["n"].get<double>(), 32.0, 1e-3);
  EXPECT_NEAR(m["plan"]["pins"][0]["animal"]["e"].get<double>(), -4.0, 1e-3);
}

TEST(Review, PageIsOneFileWithItsDataSafelyEmbedded) {
  const std::string root = testing_util::ScratchDir();
  MakeRun(root, "sim");
  WriteReview(root + "/sim", root + "/out/review.html");
  const std::string html = ReadFile(root + "/out/review.html");
  EXPECT_EQ(html.find("clip</script>"), std::string::npos);
  EXPECT_NE(html.find("clip\\u003c/script>"), std::string::npos);
  EXPECT_EQ(html.find("src=\"common.js\""), std::string::npos);
  EXPECT_EQ(html.find("/*DOAC_REVIEW_DATA*/"), std::string::npos);
  EXPECT_NE(html.find("../sim/captures/capture_000005_id3.jpg"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);  // nothing fetched from a network
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(Review, AFolderOfMissionsBecomesOneReviewWithTheSummary) {
  const std::string root = testing_util::ScratchDir();
  MakeRun(root, "a");
  MakeRun(root, "b");
  WriteFileAtomic(
      root + "/summary.csv",
      "video,frame,capture_type,bbox_w,bbox_h,det_conf\na,5,ratio_threshold,50,40,0.9\n");
  const Json d = ReviewData(root, root);
  ASSERT_EQ(d["missions"].size(), 2u);
  EXPECT_EQ(d["missions"][1]["name"], "b");
  EXPECT_EQ(d["captures"].size(), 2u);
  EXPECT_EQ(d["summary_csv"]["rows"][0][2], "ratio_threshold");
}

TEST(Review, BadInputIsOneClearError) {
  const std::string root = testing_util::ScratchDir();
  auto message = [&](const std::string& run) {
    try {
      ReviewData(run, root);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(root + "/nope").find("no such folder"), std::string::npos);
  EXPECT_NE(message(root).find("not a doac run folder"), std::string::npos);
  const std::string run = MakeRun(root, "m");
  WriteFileAtomic(run + "/captures/capture_000009.json", "{\"frame\": 9, ");
  EXPECT_NE(message(run).find("capture_000009.json: not a capture record"), std::string::npos);
  WriteFileAtomic(run + "/captures/capture_000009.json", R"({"frame": 9, "track_id": "x"})");
  EXPECT_NE(message(run).find("capture_000009.json: \"track_id\" is not an integer"),
            std::string::npos);
  fs::remove(run + "/captures/capture_000009.json");
  WriteFileAtomic(run + "/events.csv", std::string(kHeader) + "\n" + Row(1, "FLYING", 0) + "\n");
  EXPECT_NE(message(run).find("events.csv:2: unknown mission state \"FLYING\""), std::string::npos);
  // A whole row (a short one would be torn: left out with a warning).
  WriteFileAtomic(run + "/events.csv", std::string(kHeader) + "\nx" + Row(1, "SEARCH", 0) + "\n");
  EXPECT_NE(message(run).find("events.csv:2: frame_idx: \"x1\" is not a number"),
            std::string::npos);
  // Nothing half written on failure.
  EXPECT_THROW(WriteReview(run, root + "/r.html"), Error);
  EXPECT_FALSE(fs::exists(root + "/r.html"));
}

}  // namespace
}  // namespace doac::ui
