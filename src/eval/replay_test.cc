// End-to-end replays whose right answer is computed by hand from the paper's
// rules (FACTS.md "The published offline evaluation").
#include "eval/replay.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "media/capture_writer.h"
#include "media/trace.h"
#include "perception/fixture_models.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "replay_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

PoseProbs OneHot(Pose p) {
  PoseProbs probs{};
  probs[static_cast<int>(p)] = 1.f;
  return probs;
}

Detection Det(float cx, float cy, float w, float h, float conf, Pose p) {
  Detection d;
  d.box = {cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2};
  d.conf = conf;
  d.pose = OneHot(p);
  return d;
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadFile(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.push_back("");
    rows.push_back(f);
  }
  return rows;
}

ReplayOptions Quiet(const fs::path& out) {
  ReplayOptions o;
  o.out_dir = out.string();
  o.log = [](const std::string&) {};
  return o;
}

// 1920x1080 (ratio threshold: min side >= 108 px). Frames 1-3: nothing.
// From frame 4 one zebra, growing 6 px a frame in height (h = 6f + 1,
// w = 1.2 h), plus a bigger detection below the confidence threshold.
// Raw pose front-left on frames 4-6, left from frame 7.
//  - 1-3: no candidate: reset, yaw +0.15.
//  - 4-8: smoothed pose front-left (majority of the last 5): yaw +0.15.
//  - 9-10: smoothed left, side window 3 and 4 of 7: no motion.
//  - 11: side window holds 5: APPROACH, no motion.
//  - 12-17: forward 0.10 (h = 73 ... 103 < 108).
//  - 18: h = 109 >= 108: ratio_threshold capture, stop.
std::string WriteRatioTrace(const fs::path& dir) {
  const std::string path = (dir / "DJI_0018.jsonl").string();
  TraceHeader h;
  h.width = 1920;
  h.height = 1080;
  h.fps = 30;
  h.det_classes = {{0, "zebra"}};
  TraceWriter w(path, h);
  for (int f = 1; f <= 40; ++f) {
    std::vector<Detection> dets;
    if (f >= 4) {
      const float hh = 6.f * f + 1;
      dets.push_back(Det(200, 300, 600, 400, 0.2f, Pose::kLeft));  // too weak to count
      dets.push_back(Det(960, 540, 1.2f * hh, hh, 0.8f, f <= 6 ? Pose::kFrontLeft : Pose::kLeft));
    }
    w.Write(f, (f - 1) / 30.0, dets);
  }
  return path;
}

TEST(Replay, PaperProfileCapturesAtTheHandComputedFrame) {
  const fs::path dir = FreshDir("ratio");
  const std::string trace = WriteRatioTrace(dir);
  const ReplayResult r = ReplayOne(trace, "DJI_0018", Quiet(dir / "out"));
  EXPECT_EQ(r.frames, 18);  // the paper stops at its first capture
  EXPECT_EQ(r.captures, 1);
  EXPECT_EQ(r.summary.frame, 18);
  EXPECT_EQ(r.summary.capture_type, "ratio_threshold");
  EXPECT_NEAR(r.summary.bbox_h, 109, 1e-3);
  EXPECT_NEAR(r.summary.bbox_w, 130.8, 1e-3);
  EXPECT_NEAR(r.summary.det_conf, 0.8, 1e-6);

  const auto rows = ReadCsv((dir / "out" / "DJI_0018" / "events.csv").string());
  ASSERT_EQ(rows.size(), 19u);  // header + 18 frames
  const auto& head = rows[0];
  ASSERT_EQ(head.size(), 22u);
  auto col = [&](const std::string& name) {
    return static_cast<size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  auto at = [&](int frame, const std::string& name) { return rows[frame].at(col(name)); };
  const std::vector<std::string> yaw = {"",     "0.15", "0.15", "0.15", "0.15", "0.15", "0.15",
                                        "0.15", "0.15", "0",    "0",    "0",    "0",    "0",
                                        "0",    "0",    "0",    "0",    "0"};
  for (int f = 1; f <= 18; ++f) {
    EXPECT_EQ(at(f, "frame_idx"), std::to_string(f));
    EXPECT_EQ(at(f, "yaw"), yaw[f]) << "frame " << f;
    // Frame 18 captures: the reference commands nothing on it.
    EXPECT_EQ(at(f, "forward"), f >= 12 && f < 18 ? "0.1" : "0") << "frame " << f;
    EXPECT_EQ(at(f, "capture"), f == 18 ? "1" : "0") << "frame " << f;
    EXPECT_EQ(at(f, "frame_min"), "1080");
  }
  EXPECT_EQ(at(1, "state"), "ORIENT");
  EXPECT_EQ(at(1, "bbox_w"), "0");  // no target: 0, as the reference writes it
  EXPECT_EQ(at(1, "bbox_h"), "0");
  EXPECT_EQ(at(1, "x1"), "");
  EXPECT_EQ(at(4, "pose_raw"), "front-left");
  EXPECT_EQ(at(8, "pose_smooth"), "front-left");
  EXPECT_EQ(at(9, "pose_smooth"), "left");
  EXPECT_EQ(at(10, "state"), "ORIENT");
  EXPECT_EQ(at(11, "state"), "APPROACH");
  EXPECT_EQ(at(17, "min_side"), "103");
  EXPECT_EQ(at(18, "state"), "CAPTURE");
  EXPECT_EQ(at(18, "capture_reason"), "ratio_threshold");
  EXPECT_EQ(at(18, "det_conf"), "0.8");
  EXPECT_EQ(at(18, "x1"), "894.6");

  // No video in the trace: a JSON record only.
  const fs::path caps = dir / "out" / "DJI_0018" / "captures";
  ASSERT_TRUE(fs::exists(caps / "capture_000018.json"));
  EXPECT_FALSE(fs::exists(caps / "capture_000018.jpg"));
  const Json rec = Json::parse(ReadFile((caps / "capture_000018.json").string()));
  EXPECT_EQ(rec["reason"], "ratio_threshold");
  EXPECT_EQ(rec["pose"], "left");
  EXPECT_EQ(rec["cls_name"], "zebra");
  EXPECT_EQ(rec["config_digest"].get<std::string>().size(), 16u);
}

// Lateral from frame 1 but shrinking (h = 100 - 0.1 f): frames 1-5 fill the
// side window, frame 5 switches to APPROACH, frames 6..(5+N) are approach
// steps 1..N, so the timeout fires at frame 5 + N with the approach's best
// (largest min side) box: frame 6's.
std::string WriteTimeoutTrace(const fs::path& dir, const std::string& stem,
                              const std::string& video, int w, int h, int frames) {
  const std::string path = (dir / (stem + ".jsonl")).string();
  TraceHeader hd;
  hd.source = video;
  hd.width = w;
  hd.height = h;
  hd.fps = 30;
  TraceWriter tw(path, hd);
  for (int f = 1; f <= frames; ++f) {
    const float bh = (100.f - 0.1f * f) * h / 1080.f;
    tw.Write(f, (f - 1) / 30.0, {Det(w / 2.f, h / 2.f, bh, bh, 0.7f, Pose::kRight)});
  }
  return path;
}

TEST(Replay, PaperTimeoutKeepsTheBestBoxOfTheApproach) {
  const fs::path dir = FreshDir("timeout");
  const std::string trace = WriteTimeoutTrace(dir, "DJI_0142", "", 1920, 1080, 400);
  const ReplayResult r = ReplayOne(trace, "DJI_0142", Quiet(dir / "out"));
  EXPECT_EQ(r.frames, 305);  // 5 + 300 steps
  EXPECT_EQ(r.summary.frame, 305);
  EXPECT_EQ(r.summary.capture_type, "timeout_best_effort");
  EXPECT_NEAR(r.summary.bbox_h, 100 - 0.6, 1e-3);  // frame 6's box
  const Json rec = Json::parse(
      ReadFile((dir / "out" / "DJI_0142" / "captures" / "capture_000006.json").string()));
  EXPECT_EQ(rec["frame"], 6);
  EXPECT_EQ(rec["reason"], "timeout_best_effort");
}

// Frames numbered by brightness, panned over a real aerial frame.
cv::Mat Background() {
  const fs::path real =
      fs::path(DOAC_SOURCE_DIR) / ".." / "shared" / "data" / "aerial" / "plains_gazelle.jpg";
  cv::Mat img = cv::imread(real.string());
  if (img.empty()) {  // a checkout without shared data: a synthetic savanna
    img = cv::Mat(2160, 3840, CV_8UC3);
    cv::randu(img, cv::Scalar(40, 90, 90), cv::Scalar(90, 160, 150));
  }
  return img;
}

// A 640x360 clip of `frames` frames with a matching per-frame DJI sidecar:
// frame i is at latitude 0.6 + 1e-4 i, longitude 37 + 2e-4 i, abs_alt 1750 + i.
std::string WriteClipWithSrt(const fs::path& dir, int frames) {
  const cv::Mat bg = Background();
  const std::string path = (dir / "DJI_0207.avi").string();
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(640, 360));
  EXPECT_TRUE(w.isOpened());
  std::string srt;
  for (int i = 1; i <= frames; ++i) {
    cv::Mat f;
    cv::resize(bg(cv::Rect(40 * i, 600, 1920, 1080)), f, cv::Size(640, 360));
    // Frame number as the brightness of a corner patch.
    cv::rectangle(f, cv::Rect(0, 0, 32, 32), cv::Scalar::all(10 * i), cv::FILLED);
    w.write(f);
    char block[512];
    std::snprintf(block, sizeof block,
                  "%d\n00:00:00,%03d --> 00:00:00,%03d\n<font size=\"28\">FrameCnt: %d, "
                  "DiffTime: 33ms\n2024-02-01 09:30:%02d.000\n[iso: 100] [latitude: %.6f] "
                  "[longitude: %.6f] [rel_alt: %.3f abs_alt: %.3f] </font>\n\n",
                  i, (i - 1) * 33, i * 33, i, i, 0.6 + 1e-4 * i, 37.0 + 2e-4 * i, 30.0 + i,
                  1750.0 + i);
    srt += block;
  }
  w.release();
  WriteFileAtomic((dir / "DJI_0207.SRT").string(), srt);
  return path;
}

int CornerNumber(const cv::Mat& m) {
  return static_cast<int>(std::lround(m.at<cv::Vec3b>(16, 16)[1] / 10.0));
}

void ExpectExifOfFrame(const std::string& jpg, int i) {
  const ExifInfo exif = ReadExif(jpg);
  ASSERT_TRUE(exif.has_gps) << jpg;
  EXPECT_NEAR(exif.lat_deg, 0.6 + 1e-4 * i, 1e-7);
  EXPECT_NEAR(exif.lon_deg, 37.0 + 2e-4 * i, 1e-7);
  EXPECT_NEAR(exif.alt_m, 1750.0 + i, 1e-3);
  char when[32];
  std::snprintf(when, sizeof when, "2024:02:01 09:30:%02d", i);
  EXPECT_EQ(exif.datetime_original, when);
}

TEST(Replay, VideoThroughTheRealModelPathCarriesSrtGpsIntoExif) {
  const fs::path dir = FreshDir("video");
  const std::string video = WriteClipWithSrt(dir, 10);
  // A real TorchScript detector (ultralytics format) reporting one box at
  // input (320, 320) 200x150: in the 640x360 frame (letterbox pad 140 at
  // the top) that is (220, 105)-(420, 255); and a pose model that always
  // says "left" (published class order).
  const std::string det = (dir / "det.torchscript").string();
  const std::string pose = (dir / "pose.pt").string();
  WriteFixedDetector(det, {{320, 320, 200, 150, 0, 0.9f}}, {"zebra"});
  WriteFixedPoseClassifier(
      pose, {0, 0, 0, 5, 0, 0, 0, 0},
      {"front", "front-left", "front-right", "left", "right", "back-left", "back-right", "back"});
  ReplayOptions o = Quiet(dir / "out");
  o.perception.detector_path = det;
  o.perception.pose_path = pose;
  o.perception.warmup = 0;
  const auto results = Replay({video}, o);
  ASSERT_EQ(results.size(), 1u);
  // Frames 1-5 lateral, 5: APPROACH, 6: min side 150 >= 36: ratio capture.
  EXPECT_EQ(results[0].summary.frame, 6);
  EXPECT_EQ(results[0].summary.capture_type, "ratio_threshold");
  EXPECT_NEAR(results[0].summary.bbox_w, 200, 1.5);
  EXPECT_NEAR(results[0].summary.bbox_h, 150, 1.5);
  const fs::path caps = dir / "out" / "DJI_0207" / "captures";
  const std::string jpg = (caps / "capture_000006.jpg").string();
  ExpectExifOfFrame(jpg, 6);
  const cv::Mat full = cv::imread(jpg);
  EXPECT_EQ(full.cols, 640);
  EXPECT_EQ(CornerNumber(full), 6);
  const cv::Mat crop = cv::imread((caps / "capture_000006_crop.jpg").string());
  EXPECT_NEAR(crop.cols, 200, 2);
  EXPECT_NEAR(crop.rows, 150, 2);
  const auto summary = ReadSummaryCsv((dir / "out" / "summary.csv").string());
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].video, "DJI_0207");
}

TEST(Replay, TraceNamingItsVideoFetchesTheCaptureFrame) {
  const fs::path dir = FreshDir("trace_video");
  WriteClipWithSrt(dir, 20);
  // Relative video name: found beside the trace. With a 10-step timeout the
  // capture fires at frame 15 and keeps frame 6's box: the image is frame 6.
  const std::string trace = WriteTimeoutTrace(dir, "t", "DJI_0207.avi", 640, 360, 20);
  ReplayOptions o = Quiet(dir / "out");
  o.config = {{"mission", {{"paper", {{"timeout_steps", 10}}}}}};
  const auto results = Replay({trace}, o);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].name, "DJI_0207");  // named after the video
  EXPECT_EQ(results[0].summary.frame, 15);
  EXPECT_EQ(results[0].summary.capture_type, "timeout_best_effort");
  const fs::path caps = dir / "out" / "DJI_0207" / "captures";
  const std::string jpg = (caps / "capture_000006.jpg").string();
  ExpectExifOfFrame(jpg, 6);
  EXPECT_EQ(CornerNumber(cv::imread(jpg)), 6);
}

TEST(Replay, ShardsAndJobsMergeIntoOneSummary) {
  const fs::path dir = FreshDir("shards");
  std::vector<std::string> sources;
  for (int i = 0; i < 5; ++i) {
    sources.push_back(WriteTimeoutTrace(dir, "v" + std::to_string(i), "", 1920, 1080, 10 + 5 * i));
  }
  sources.push_back(WriteRatioTrace(dir));
  ReplayOptions o = Quiet(dir / "out");
  o.jobs = 2;
  o.config = {{"mission", {{"paper", {{"timeout_steps", 12}}}}}};
  for (int k = 0; k < 2; ++k) {
    o.shard_k = k;
    o.shard_n = 2;
    const auto res = Replay(sources, o);
    EXPECT_EQ(res.size(), 3u);
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "summary-shard-0-of-2.csv"));
  const auto rows = CollectSummaries({(dir / "out").string()});
  ASSERT_EQ(rows.size(), 6u);
  // v0 (10 frames) and v1 (15) end before the 12-step timeout fires at
  // frame 5 + 12 = 17: "none", at their last frame.
  EXPECT_EQ(rows[0].video, "DJI_0018");
  EXPECT_EQ(rows[0].capture_type, "ratio_threshold");
  EXPECT_EQ(rows[1].video, "v0");
  EXPECT_EQ(rows[1].capture_type, "none");
  EXPECT_EQ(rows[1].frame, 10);
  EXPECT_EQ(rows[2].capture_type, "none");
  EXPECT_EQ(rows[2].frame, 15);
  EXPECT_EQ(rows[3].capture_type, "timeout_best_effort");  // v2: 20 frames
  EXPECT_EQ(rows[3].frame, 17);
  const SummaryStats s = ComputeStats(rows);
  EXPECT_EQ(s.success, 1);
  EXPECT_EQ(s.timeout, 3);
  EXPECT_EQ(s.none, 2);
}

TEST(Replay, BadInputsAreOneLineErrors) {
  const fs::path dir = FreshDir("bad");
  int k = 0, n = 0;
  EXPECT_THROW(ParseShard("3/2", &k, &n), Error);
  ParseShard("1/4", &k, &n);
  EXPECT_EQ(k, 1);
  EXPECT_EQ(n, 4);
  EXPECT_THROW(ParseShard("x", &k, &n), Error);
  EXPECT_EQ(SelectShard({"a", "b", "c", "d", "e"}, 1, 2), (std::vector<std::string>{"b", "d"}));
  ReplayOptions o = Quiet(dir / "out");
  try {
    ReplayOne((dir / "clip.mp4").string(), "clip", o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--detector"), std::string::npos) << e.what();
  }
  WriteFileAtomic((dir / "broken.jsonl").string(),
                  "{\"doac_trace\": 1, \"width\": 100, "
                  "\"height\": 100}\n{\"frame\": 1, \n");  // not the last line: not a torn write
  try {
    Replay({(dir / "broken.jsonl").string()}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.jsonl:2:"), std::string::npos) << e.what();
  }
  o.profile = "nonsense";
  EXPECT_THROW(ReplayOne(WriteRatioTrace(dir), "x", o), Error);
}

}  // namespace
}  // namespace doac
