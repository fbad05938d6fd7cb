#include "eval/summary.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

// The paper's Table 1 (confidences chosen to average 0.83 / 0.77).
std::vector<SummaryRow> PaperTable() {
  return {
      {"DJI_0006", 585, "timeout_best_effort", 39, 43, 0.70},
      {"DJI_0007", 2005, "timeout_best_effort", 133, 73, 0.80},
      {"DJI_0018", 123, "ratio_threshold", 400, 318, 0.80},
      {"DJI_0019", 6, "ratio_threshold", 573, 443, 0.85},
      {"DJI_0070", 764, "timeout_best_effort", 158, 121, 0.78},
      {"DJI_0142", 305, "timeout_best_effort", 128, 117, 0.80},
      {"DJI_0207", 6, "ratio_threshold", 441, 448, 0.84},
  };
}

TEST(Summary, ReproducesThePapersAggregates) {
  const SummaryStats s = ComputeStats(PaperTable());
  EXPECT_EQ(s.sources, 7);
  EXPECT_EQ(s.success, 3);
  EXPECT_EQ(s.timeout, 4);
  EXPECT_NEAR(s.success_rate, 0.429, 5e-4);
  EXPECT_NEAR(s.mean_frame_success, 45.0, 1e-9);
  EXPECT_NEAR(s.mean_frame_timeout, 914.75, 1e-9);
  EXPECT_NEAR(s.mean_w_success, 471.33, 0.01);
  EXPECT_NEAR(s.mean_h_success, 403.0, 1e-9);
  EXPECT_NEAR(s.mean_w_timeout, 114.5, 1e-9);
  EXPECT_NEAR(s.mean_h_timeout, 88.5, 1e-9);
  EXPECT_NEAR(s.mean_conf_success, 0.83, 1e-9);
  EXPECT_NEAR(s.mean_conf_timeout, 0.77, 1e-9);
  const std::string text = FormatSummary(PaperTable());
  EXPECT_NE(text.find("3 of 7 sources (42.9 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("mean capture frame: success 45.0 vs timeout 914.8"), std::string::npos);
  EXPECT_NE(text.find("mean box: success 471.3x403.0 px vs timeout 114.5x88.5 px"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("mean detector confidence: success 0.83 vs timeout 0.77"), std::string::npos);
}

TEST(Summary, NoneCountsAgainstSuccessRate) {
  auto rows = PaperTable();
  rows.push_back({"DJI_0300", 1200, "none", 0, 0, 0});
  const SummaryStats s = ComputeStats(rows);
  EXPECT_EQ(s.none, 1);
  EXPECT_NEAR(s.success_rate, 3.0 / 8, 1e-12);
  EXPECT_NEAR(s.mean_frame_timeout, 914.75, 1e-9);
}

TEST(Summary, CsvRoundTripAndShardMerge) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "summary_test";
  fs::remove_all(dir);
  const auto rows = PaperTable();
  std::vector<SummaryRow> a, b;
  for (size_t i = 0; i < rows.size(); ++i) (i % 2 ? b : a).push_back(rows[i]);
  WriteSummaryCsv((dir / "out" / "summary-shard-0-of-2.csv").string(), a);
  WriteSummaryCsv((dir / "out" / "summary-shard-1-of-2.csv").string(), b);
  const auto merged = CollectSummaries({(dir / "out").string()});
  ASSERT_EQ(merged.size(), 7u);
  EXPECT_EQ(merged[0].video, "DJI_0006");
  EXPECT_EQ(merged[3].video, "DJI_0019");
  EXPECT_EQ(merged[3].frame, 6);
  EXPECT_EQ(merged[3].capture_type, "ratio_threshold");
  EXPECT_DOUBLE_EQ(merged[3].bbox_w, 573);
  EXPECT_DOUBLE_EQ(merged[3].det_conf, 0.85);
  EXPECT_EQ(FormatSummary(merged), FormatSummary(rows));

  // The same video in two inputs is an error naming both.
  WriteSummaryCsv((dir / "again.csv").string(), {rows[0]});
  try {
    CollectSummaries({(dir / "out").string(), (dir / "again.csv").string()});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("DJI_0006"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("summary-shard-0-of-2.csv"), std::string::npos);
  }
}

TEST(Summary, QuotesAndBadFiles) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "summary_test2";
  fs::remove_all(dir);
  WriteSummaryCsv((dir / "q.csv").string(), {{"a,\"b\"", 3, "none", 0, 0, 0}});
  EXPECT_EQ(ReadSummaryCsv((dir / "q.csv").string())[0].video, "a,\"b\"");
  WriteFileAtomic((dir / "bad.csv").string(),
                  "video,frame,capture_type,bbox_w,bbox_h,det_conf\nx,1,none,0,zero,0\n");
  try {
    ReadSummaryCsv((dir / "bad.csv").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2:"), std::string::npos) << e.what();
  }
  fs::create_directories(dir / "empty");
  EXPECT_THROW(CollectSummaries({(dir / "empty").string()}), Error);
  EXPECT_THROW(CollectSummaries({(dir / "nope").string()}), Error);
}

// Abuse (issue 26): these rows were summarized without a word (NaN means,
// negative boxes, a typo counted as "never captured").
TEST(Summary, RefusesNonFiniteOrNegativeValuesAndUnknownCaptureTypes) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("summary_abuse_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string path = (dir / "s.csv").string();
  struct Case {
    std::string row, why;
  };
  const std::vector<Case> cases = {
      {"a,5,ratio_threshold,nan,40,0.9", "s.csv:3: bbox_w: \"nan\" is not a box side"},
      {"a,5,ratio_threshold,50,inf,0.9", "s.csv:3: bbox_h: \"inf\" is not a box side"},
      {"a,5,ratio_threshold,-50,40,0.9", "s.csv:3: bbox_w: \"-50\" is not a box side"},
      {"a,5,ratio_threshold,50,-1e-3,0.9", "s.csv:3: bbox_h: \"-1e-3\" is not a box side"},
      {"a,5,ratio_threshold,50,40,nan", "s.csv:3: det_conf: \"nan\" is not a detector conf"},
      {"a,5,ratio_threshold,50,40,1.5", "s.csv:3: det_conf: \"1.5\" is not a detector conf"},
      {"a,nan,ratio_threshold,50,40,0.9", "s.csv:3: frame: \"nan\" is not a frame number"},
      {"a,-3,ratio_threshold,50,40,0.9", "s.csv:3: frame: \"-3\" is not a frame number"},
      {"a,2.5,ratio_threshold,50,40,0.9", "s.csv:3: frame: \"2.5\" is not a frame number"},
      {"a,5,ratio_treshold,50,40,0.9",
       "s.csv:3: capture_type: unknown capture type \"ratio_treshold\" (did you mean "
       "\"ratio_threshold\"?)"},
      {"a,5,timeout,50,40,0.9",
       "s.csv:3: capture_type: unknown capture type \"timeout\" (did you mean "
       "\"timeout_best_effort\"?)"},
      {"a,5,abs_x500,50,40,0.9", "s.csv:3: capture_type: unknown capture type \"abs_x500\""},
      {"a,5,,50,40,0.9", "s.csv:3: capture_type: unknown capture type \"\""},
  };
  for (const Case& c : cases) {
    WriteFileAtomic(
        path, "video,frame,capture_type,bbox_w,bbox_h,det_conf\nok,1,none,0,0,0\n" + c.row + "\n");
    try {
      ReadSummaryCsv(path);
      ADD_FAILURE() << c.row << ": expected an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.why), std::string::npos) << c.row << ": " << e.what();
    }
    // `doac summarize DIR` reads the same way.
    EXPECT_THROW(CollectSummaries({dir.string()}), Error) << c.row;
  }
  WriteFileAtomic(path,
                  "video,frame,capture_type,bbox_w,bbox_h,det_conf\na,0,none,0,0,0\n"
                  "b,9,abs_640x480,700.5,500,1\nc,7,abs_1e3x2.5e2,1000,250,0.5\n");
  EXPECT_EQ(ReadSummaryCsv(path).size(), 3u);
  EXPECT_EQ(CaptureTypeError("abs_500x500"), "");
}

TEST(Summary, QuotedNewlineThatReplayWritesReadsBack) {
  const fs::path dir = fs::path(testing::TempDir()) / ("summary_nl_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // A source file named "a\nb.jsonl" gives the video name "a\nb".
  WriteSummaryCsv((dir / "s.csv").string(),
                  {{"a\nb", 3, "none", 0, 0, 0}, {"c\r\n\"d\"", 4, "none", 0, 0, 0}});
  const auto rows = ReadSummaryCsv((dir / "s.csv").string());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].video, "a\nb");
  EXPECT_EQ(rows[1].video, "c\r\n\"d\"");
  EXPECT_EQ(rows[1].frame, 4);
  // Errors still name the line the record starts on.
  WriteFileAtomic((dir / "bad.csv").string(),
                  "video,frame,capture_type,bbox_w,bbox_h,det_conf\n\"x\ny\",1,none,0,0,0\n"
                  "z,2,none,0,0\n");
  try {
    ReadSummaryCsv((dir / "bad.csv").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:4: expected 6 fields, got 5"), std::string::npos)
        << e.what();
  }
}

TEST(Summary, DecodeGapRoundTripsAndOldFilesRead) {
  const fs::path dir = fs::path(testing::TempDir()) / ("summary_gap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SummaryRow damaged{"DJI_0001", 28, "none", 0, 0, 0, 28, 30};
  SummaryRow trace{"t", 5, "none", 0, 0, 0};
  WriteSummaryCsv((dir / "s.csv").string(), {damaged, trace});
  EXPECT_NE(ReadFile((dir / "s.csv").string()).find("DJI_0001,28,none,0.0,0.0,0.0000,28,30\n"),
            std::string::npos);
  const auto rows = ReadSummaryCsv((dir / "s.csv").string());
  EXPECT_EQ(rows[0].frames_decoded, 28);
  EXPECT_EQ(rows[0].frames_expected, 30);
  EXPECT_TRUE(IsDamaged(rows[0]));
  EXPECT_EQ(rows[1].frames_expected, -1);
  EXPECT_FALSE(IsDamaged(rows[1]));
  EXPECT_NE(FormatSummary(rows).find("damaged video: DJI_0001: decoded 28 of the 30 frames it "
                                     "declares"),
            std::string::npos);
  SummaryRow video{"v", 3, "none", 0, 0, 0};
  DecodeStats ds;
  ds.expected = 30;
  ds.decoded = 12;
  RecordDecodeStats(ds, &video);  // stopped early (a capture): no claim
  EXPECT_EQ(video.frames_expected, -1);
  ds.at_end = true;
  RecordDecodeStats(ds, &video);
  EXPECT_EQ(video.frames_decoded, 12);
  EXPECT_TRUE(IsDamaged(video));
  WriteFileAtomic((dir / "old.csv").string(),
                  "video,frame,capture_type,bbox_w,bbox_h,det_conf\nx,1,none,0,0,0\n");
  EXPECT_EQ(ReadSummaryCsv((dir / "old.csv").string())[0].frames_expected, -1);
}

TEST(Summary, FolderWithOnlyFinishedSourcesSummarizesAndTheirRowsWin) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("summary_finished_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  MarkSourceFinished((dir / "out" / "A").string(), {"A", 10, "ratio_threshold", 200, 150, 0.9});
  MarkSourceFinished((dir / "out" / "B").string(), {"B", 50, "none", 0, 0, 0});
  fs::create_directories(dir / "out" / "C");  // started, never finished
  auto rows = CollectSummaries({(dir / "out").string()});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].video, "A");
  EXPECT_EQ(rows[1].frame, 50);
  // A summary that is one source behind (killed between the two writes),
  // plus an older run's row the folder still holds.
  WriteSummaryCsv((dir / "out" / "summary.csv").string(),
                  {{"B", 7, "none", 0, 0, 0}, {"Z", 9, "none", 0, 0, 0}});
  rows = CollectSummaries({(dir / "out").string()});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].video, "B");
  EXPECT_EQ(rows[1].frame, 50);
  EXPECT_EQ(rows[2].video, "Z");
  ForgetFinishedSource((dir / "out" / "A").string());
  EXPECT_EQ(ListFinishedSources((dir / "out").string()).size(), 1u);
}

}  // namespace
}  // namespace doac
