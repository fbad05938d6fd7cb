// Issue 13 end to end: simulated and replayed missions write records with
// the re-identification fields, the simulator measures them against ground
// truth, and `doac export` turns the run folders into every format.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "core/atomic_file.h"
#include "eval/montecarlo.h"
#include "eval/replay.h"
#include "eval/sim_mission.h"
#include "export/export.h"
#include "media/trace.h"
#include "sim/scenario.h"

namespace doac {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p =
      fs::path(::testing::TempDir()) / ("reid_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

Json SimConfig(const std::string& scenario, double seconds) {
  return SimMissionConfig(Json::object(), sim::LoadScenario(scenario),
                          {"sim.duration_s=" + std::to_string(seconds)});
}

TEST(ReidMetrics, AggregatePoolsFlanksAndPositionErrors) {
  SimEpisodeMetrics a, b;
  a.policy = b.policy = "orbit";
  a.sim_seconds = b.sim_seconds = 60;
  a.usable_left = 2, a.usable_right = 1, a.both_flanks_usable = 1;
  b.usable_left = 1, b.usable_right = 2, b.both_flanks_usable = 1;
  a.position_errors_m = {1, 3, 2};
  b.position_errors_m = {4};
  const SimAggregate g = Aggregate({a, b});
  EXPECT_EQ(g.usable_left, 3);
  EXPECT_EQ(g.usable_right, 3);
  EXPECT_EQ(g.both_flanks_usable, 2);
  EXPECT_DOUBLE_EQ(g.both_flanks_usable_per_min, 1.0);  // 2 in 2 minutes
  EXPECT_EQ(g.positions, 4);
  EXPECT_DOUBLE_EQ(g.position_error_median_m, 2.5);
  EXPECT_NEAR(g.position_error_p90_m, 3.7, 1e-9);  // between 3 and 4
  const Json j = AggregateJson(g);
  for (const char* k : {"both_flanks_usable_per_min", "both_flanks_usable", "usable_left",
                        "usable_right", "position_error_median_m", "position_error_p90_m"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_TRUE(AggregateJson(Aggregate({SimEpisodeMetrics()}))["position_error_p90_m"].is_null());
  EXPECT_NE(CompareTable({g}).find("both_flanks/min"), std::string::npos);
}

TEST(ReidMetrics, OrbitPhotographsBothFlanksAndLocatesTheAnimal) {
  // One zebra: the orbit profile must get both of its flanks, and every
  // capture's animal position must land near where the zebra stood.
  int both = 0;
  std::vector<double> errors;
  for (uint64_t seed = 9100; seed < 9106 && both == 0; ++seed) {
    const SimEpisodeResult r = RunSimEpisode({SimConfig("single", 120), "orbit", seed, ""});
    both += r.metrics.both_flanks_usable;
    errors.insert(errors.end(), r.metrics.position_errors_m.begin(),
                  r.metrics.position_errors_m.end());
    for (const SimCapture& c : r.captures) {
      if (c.animal_id >= 0) {
        EXPECT_GE(c.position_error_m, 0);
      }
    }
  }
  EXPECT_GE(both, 1);
  ASSERT_FALSE(errors.empty());
  for (double e : errors) EXPECT_LT(e, 3.0);
}

TEST(ReidExport, EveryFormatFromASimRun) {
  const fs::path d = FreshDir("sim");
  RunSimEpisode({SimConfig("single", 60), "orbit", 9100, (d / "run").string()});
  const std::vector<ExportCapture> caps = ReadCaptures({(d / "run").string()});
  ASSERT_FALSE(caps.empty());
  for (const ExportCapture& c : caps) {
    EXPECT_EQ(c.rec.mission_id.rfind("sim:seed9100:orbit:", 0), 0u) << c.rec.mission_id;
    EXPECT_EQ(c.individual, c.rec.mission_id + "/" + std::to_string(c.rec.track_id));
    EXPECT_TRUE(c.rec.quality.has_value());
    EXPECT_GT(c.rec.quality->laplacian_var, 0);  // scored on the rendered pixels
    EXPECT_TRUE(c.rec.animal.has_value());
    EXPECT_TRUE(c.rec.flank.has_value());
    EXPECT_EQ(c.rec.cls_name, "zebra");
    EXPECT_FALSE(c.rec.time_utc.empty());
  }
  const ExportConfig cfg = ExportConfigFromConfig(Json::object());
  for (const char* f : {"wildbook", "wildbook-xlsx", "coco", "lca"}) {
    const ExportSummary s =
        Export({(d / "run").string()}, ParseExportFormat(f), cfg, (d / f).string());
    EXPECT_GT(s.captures_exported, 0) << f;
    EXPECT_LE(s.captures_exported, s.captures_read) << f;
    EXPECT_FALSE(s.files.empty()) << f;
  }
  const Json rows = Json::parse(ReadFile((d / "wildbook" / "wildbook-rows-0001.json").string()));
  const Json& f = rows["rows"][0]["fields"];
  EXPECT_EQ(f["Encounter.genus"], "Equus");
  EXPECT_TRUE(f.contains("Encounter.decimalLatitude"));
  EXPECT_TRUE(f.contains("Encounter.year"));
  EXPECT_EQ(f["Encounter.mediaAsset0.bboxSource"], "doac-sim-perception");
}

// A 320x180 clip with a DJI-style sidecar (GPS, height, time) and a trace
// of one big left-flank zebra: a replayed run as a field user has it.
std::string WriteClipTraceAndSrt(const fs::path& dir, int frames) {
  cv::VideoWriter w((dir / "DJI_0300.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    30, cv::Size(320, 180));
  EXPECT_TRUE(w.isOpened());
  std::string srt;
  for (int i = 1; i <= frames; ++i) {
    cv::Mat f(180, 320, CV_8UC3);
    cv::randu(f, cv::Scalar(40, 90, 90), cv::Scalar(90, 160, 150));
    w.write(f);
    char block[512];
    std::snprintf(block, sizeof block,
                  "%d\n00:00:%02d,%03d --> 00:00:%02d,%03d\n<font size=\"28\">FrameCnt: %d, "
                  "DiffTime: 33ms\n2024-02-01 09:30:%02d.000\n[iso: 100] [latitude: %.6f] "
                  "[longitude: %.6f] [rel_alt: 30.000 abs_alt: 1780.000] </font>\n\n",
                  i, (i - 1) * 33 / 1000, (i - 1) * 33 % 1000, i * 33 / 1000, i * 33 % 1000, i,
                  i % 60, 0.6, 37.0);  // SRT milliseconds have 3 digits (the seconds carry)
    srt += block;
  }
  w.release();
  WriteFileAtomic((dir / "DJI_0300.SRT").string(), srt);
  const std::string trace = (dir / "DJI_0300.jsonl").string();
  TraceHeader hd;
  hd.source = "DJI_0300.avi";
  hd.width = 320;
  hd.height = 180;
  hd.fps = 30;
  hd.det_classes = {{0, "plains_zebra"}};
  TraceWriter tw(trace, hd);
  for (int i = 1; i <= frames; ++i) {
    Detection d;
    d.box = Box{60.3f, 40.7f, 250.2f, 150.4f};
    d.conf = 0.9f;
    PoseProbs p;
    p.fill(0.02f);
    p[static_cast<int>(Pose::kLeft)] = 0.86f;
    d.pose = p;
    tw.Write(i, (i - 1) / 30.0, {d});
  }
  tw.Close();
  return trace;
}

TEST(ReidExport, EveryFormatFromAReplayedVideo) {
  const fs::path d = FreshDir("replay");
  const std::string trace = WriteClipTraceAndSrt(d, 60);
  ReplayOptions o;
  o.out_dir = (d / "run").string();
  o.profile = "paper";
  o.log = [](const std::string&) {};
  Replay({trace}, o);
  const std::vector<ExportCapture> caps = ReadCaptures({(d / "run").string()});
  ASSERT_EQ(caps.size(), 1u);
  const ExportCapture& c = caps[0];
  EXPECT_FALSE(c.image_path.empty());
  EXPECT_EQ(c.rec.cls_name, "plains_zebra");
  ASSERT_TRUE(c.rec.animal.has_value());  // GPS and height from the sidecar
  // Recorded video: the sidecar's time, never the wall clock.
  EXPECT_EQ(c.rec.time_utc.substr(0, 10), "2024-02-01") << c.rec.time_utc;
  const ExportConfig cfg = ExportConfigFromConfig(Json::object());
  for (const char* f : {"wildbook", "wildbook-xlsx", "coco", "lca"}) {
    const ExportSummary s =
        Export({(d / "run").string()}, ParseExportFormat(f), cfg, (d / f).string());
    EXPECT_EQ(s.captures_exported, 1) << f;
  }
  const Json rows = Json::parse(ReadFile((d / "wildbook" / "wildbook-rows-0001.json").string()));
  const Json& f = rows["rows"][0]["fields"];
  EXPECT_EQ(f["Encounter.year"], 2024);
  EXPECT_EQ(f["Encounter.mediaAsset0.bbox"], "60,40,191,111");
  EXPECT_EQ(f["Encounter.mediaAsset0.viewpoint"], "left");
  const Json coco = Json::parse(ReadFile((d / "coco" / "annotations.json").string()));
  EXPECT_NEAR(coco["images"][0]["gps_lat_captured"].get<double>(), 0.6, 1e-9);
}

}  // namespace
}  // namespace doac
