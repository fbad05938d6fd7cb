#include "media/trace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"

namespace doac {
namespace {

namespace fs = std::filesystem;

std::string TmpPath(const std::string& name) {
  const fs::path dir = fs::path(DOAC_BINARY_DIR) / "trace_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

// The published checkpoint's class order (FACTS.md): not canonical.
const std::vector<std::string> kModelOrder = {"front", "front-left", "front-right", "left",
                                              "right", "back-left",  "back-right",  "back"};

std::string ErrorOf(const std::string& path) {
  try {
    ReadTrace(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Trace, RoundTripMapsModelPoseOrderToCanonical) {
  const std::string path = TmpPath("round.jsonl");
  TraceHeader h;
  h.source = "DJI_0001.MP4";
  h.width = 3840;
  h.height = 2160;
  h.fps = 29.97;
  h.pose_classes = kModelOrder;
  h.det_classes = {{0, "zebra"}, {1, "giraffe"}};
  PoseProbs left{};
  left[static_cast<int>(Pose::kLeft)] = 0.7f;
  left[static_cast<int>(Pose::kBackLeft)] = 0.3f;
  {
    TraceWriter w(path, h);
    Detection d;
    d.box = {10.5f, 20.25f, 400.f, 300.f};
    d.conf = 0.91f;
    d.cls = 1;
    d.pose = left;
    Detection nopose;
    nopose.box = {1, 2, 3, 4};
    nopose.conf = 0.3f;
    w.Write(1, 0.0, {d, nopose});
    w.Write(3, 2 / 29.97, {});
  }
  // In the file, pose slots follow the header's order: "left" is slot 3.
  const std::string text = ReadFile(path);
  EXPECT_NE(text.find("\"pose\": [0, 0, 0, 0.699999988, 0, 0.300000012, 0, 0]"), std::string::npos)
      << text;

  TraceHeader back;
  const auto frames = ReadTrace(path, &back);
  EXPECT_EQ(back.source, "DJI_0001.MP4");
  EXPECT_EQ(back.width, 3840);
  EXPECT_EQ(back.height, 2160);
  EXPECT_DOUBLE_EQ(back.fps, 29.97);
  EXPECT_EQ(back.pose_classes, kModelOrder);
  EXPECT_EQ(back.det_classes.at(1), "giraffe");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].frame, 1);
  EXPECT_EQ(frames[1].frame, 3);
  EXPECT_NEAR(frames[1].t, 2 / 29.97, 1e-9);
  ASSERT_EQ(frames[0].detections.size(), 2u);
  const Detection& d = frames[0].detections[0];
  EXPECT_FLOAT_EQ(d.box.x1, 10.5f);
  EXPECT_FLOAT_EQ(d.box.y1, 20.25f);
  EXPECT_FLOAT_EQ(d.conf, 0.91f);
  EXPECT_EQ(d.cls, 1);
  ASSERT_TRUE(d.pose.has_value());
  EXPECT_EQ(ArgMax(*d.pose), Pose::kLeft);
  for (int i = 0; i < kNumPoses; ++i) EXPECT_FLOAT_EQ((*d.pose)[i], left[i]) << i;
  EXPECT_FALSE(frames[0].detections[1].pose.has_value());
  EXPECT_TRUE(frames[1].detections.empty());
}

TEST(Trace, ErrorsNameFileAndLine) {
  const std::string hdr =
      "{\"doac_trace\": 1, \"source\": \"\", \"width\": 100, \"height\": 100, \"fps\": 30}\n";
  const std::string p1 = TmpPath("bad_box.jsonl");
  WriteFileAtomic(p1, hdr + "{\"frame\": 1, \"detections\": []}\n" +
                          "{\"frame\": 2, \"detections\": [{\"xyxy\": [1, 2, 3], \"conf\": 1}]}\n");
  EXPECT_NE(ErrorOf(p1).find("bad_box.jsonl:3: detection 1: \"xyxy\" must be 4 numbers"),
            std::string::npos)
      << ErrorOf(p1);

  // Not JSON, and not the last line: an error (a torn write is only ever last).
  const std::string p2 = TmpPath("garbled.jsonl");
  WriteFileAtomic(
      p2, hdr + "{\"frame\": 1, \"detections\": []}\n{\"frame\": 2, \"dete\n" + "{\"frame\": 3}\n");
  EXPECT_NE(ErrorOf(p2).find("garbled.jsonl:3: not a JSON line: "), std::string::npos)
      << ErrorOf(p2);

  const std::string p3 = TmpPath("order.jsonl");
  WriteFileAtomic(p3, hdr + "{\"frame\": 2, \"detections\": []}\n{\"frame\": 2}\n");
  EXPECT_NE(ErrorOf(p3).find("order.jsonl:3: frame 2 after frame 2"), std::string::npos);

  const std::string p4 = TmpPath("noheader.jsonl");
  WriteFileAtomic(p4, "{\"frame\": 1, \"detections\": []}\n");
  EXPECT_NE(ErrorOf(p4).find("noheader.jsonl:1: not a doac trace"), std::string::npos);

  const std::string p5 = TmpPath("poses.jsonl");
  WriteFileAtomic(p5, "{\"doac_trace\": 1, \"pose_classes\": [\"front\", \"left\"]}\n");
  EXPECT_NE(ErrorOf(p5).find("poses.jsonl:1: pose_classes must list 8 names"), std::string::npos);

  const std::string p6 = TmpPath("posecount.jsonl");
  WriteFileAtomic(p6, hdr +
                          "{\"frame\": 1, \"detections\": [{\"xyxy\": [1, 2, 3, 4], "
                          "\"conf\": 0.5, \"pose\": [1, 0]}]}\n");
  EXPECT_NE(ErrorOf(p6).find("posecount.jsonl:2: detection 1: \"pose\" must be 8"),
            std::string::npos);

  EXPECT_NE(ErrorOf(TmpPath("missing.jsonl")).find("missing.jsonl: cannot open"),
            std::string::npos);
}

TEST(Trace, WriterRejectsBadPoseNames) {
  TraceHeader h;
  h.pose_classes = {"front", "front", "left", "back-left", "back", "back-right", "right", "x"};
  EXPECT_THROW(TraceWriter(TmpPath("w.jsonl"), h), Error);
}

TEST(Trace, MissingTimeFollowsFps) {
  const std::string p = TmpPath("notime.jsonl");
  WriteFileAtomic(p,
                  "{\"doac_trace\": 1, \"width\": 100, \"height\": 100, \"fps\": 10}\n"
                  "{\"frame\": 11, \"detections\": []}\n");
  const auto f = ReadTrace(p);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_DOUBLE_EQ(f[0].t, 1.0);
}

// Collects what a reader logs.
struct Logged {
  std::vector<std::string> lines;
  TraceReader::Log log() {
    return [this](const std::string& l) { lines.push_back(l); };
  }
};

const char* kHdr = "{\"doac_trace\": 1, \"width\": 100, \"height\": 100, \"fps\": 10}\n";

TEST(Trace, TornLastLineReadsItsPrefixWithOneWarning) {
  const std::string p = TmpPath("torn.jsonl");
  WriteFileAtomic(p, std::string(kHdr) + "{\"frame\": 1, \"detections\": []}\n" +
                         "{\"frame\": 2, \"detections\": []}\n{\"frame\": 3, \"detec");
  Logged logged;
  const auto frames = ReadTrace(p, nullptr, logged.log());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].frame, 2);
  ASSERT_EQ(logged.lines.size(), 1u);
  EXPECT_NE(logged.lines[0].find("torn.jsonl:4: torn last line"), std::string::npos)
      << logged.lines[0];
  EXPECT_NE(logged.lines[0].find("the 2 frames before it"), std::string::npos);
}

TEST(Trace, NonFiniteDetectionsAreNeverWrittenAndReadAsDropped) {
  const std::string p = TmpPath("nan.jsonl");
  TraceHeader h;
  h.width = 100;
  h.height = 100;
  h.fps = 10;
  {
    TraceWriter w(p, h);
    Detection bad;
    bad.box = {std::nanf(""), 1, 20, 20};
    bad.conf = 0.9f;
    Detection good;
    good.box = {10, 10, 50, 60};
    good.conf = 0.8f;
    w.Write(1, 0.0, {bad, good});
  }
  const std::string text = ReadFile(p);
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;  // valid JSON: null
  EXPECT_TRUE(Json::parse(text.substr(text.find('\n') + 1)).is_object());
  Logged logged;
  const auto frames = ReadTrace(p, nullptr, logged.log());
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].detections.size(), 1u);
  EXPECT_FLOAT_EQ(frames[0].detections[0].box.y2, 60);
  ASSERT_EQ(logged.lines.size(), 1u);
  EXPECT_NE(logged.lines[0].find("nan.jsonl: dropped 1 detection (1 non-finite box)"),
            std::string::npos)
      << logged.lines[0];
}

TEST(Trace, NanLiteralsOfOlderTracesReplay) {
  // What doac used to write for a detector that output NaN.
  const std::string p = TmpPath("oldnan.jsonl");
  WriteFileAtomic(p, std::string(kHdr) +
                         "{\"frame\": 1, \"t\": 0, \"detections\": [{\"xyxy\": [-nan, 2, 30, "
                         "40], \"conf\": 0.5, \"cls\": 0}, {\"xyxy\": [1, 2, 30, 40], \"conf\": "
                         "0.5, \"cls\": 0, \"pose\": [NaN, 0, 0, 0, 0, 0, 0, 1]}]}\n"
                         "{\"frame\": 2, \"t\": inf, \"detections\": []}\n");
  Logged logged;
  const auto frames = ReadTrace(p, nullptr, logged.log());
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(frames[0].detections.size(), 1u);
  EXPECT_FALSE(frames[0].detections[0].pose.has_value());  // not probabilities
  EXPECT_DOUBLE_EQ(frames[1].t, 0.1);                      // from fps
  ASSERT_EQ(logged.lines.size(), 1u);
  EXPECT_NE(logged.lines[0].find("1 detection (1 non-finite box)"), std::string::npos)
      << logged.lines[0];
  EXPECT_NE(logged.lines[0].find("1 pose vector (1 not probabilities)"), std::string::npos);
  EXPECT_NE(logged.lines[0].find("1 frame time"), std::string::npos);
}

TEST(Trace, OutOfRangeValuesAreDroppedCountedAndReportedOnce) {
  const std::string p = TmpPath("range.jsonl");
  auto det = [](const std::string& xyxy, const std::string& conf, const std::string& cls,
                const std::string& pose) {
    std::string s = "{\"xyxy\": [" + xyxy + "], \"conf\": " + conf + ", \"cls\": " + cls;
    if (!pose.empty()) s += ", \"pose\": [" + pose + "]";
    return s + "}";
  };
  const std::string ok = "10, 10, 50, 50";
  WriteFileAtomic(p,
                  "{\"doac_trace\": 1, \"width\": 100, \"height\": 100}\n"
                  "{\"frame\": 1, \"t\": -1e9, \"detections\": [" +
                      det(ok, "55", "0", "") + ", " + det(ok, "-3", "0", "") + ", " +
                      det(ok, "0.5", "1099511627776", "") + ", " +
                      det("50, 10, 10, 50", "0.5", "0", "") + ", " +
                      det("10, 10, 1e300, 50", "0.5", "0", "") + ", " +
                      det(ok, "0.5", "0", "-1, 1, 1, 0, 0, 0, 0, 0") + ", " +
                      det(ok, "0.5", "0", "1e300, 0, 0, 0, 0, 0, 0, 0") + ", " +
                      det(ok, "0.7", "3", "0, 0, 0, 1, 0, 0, 0, 0") + "]}\n");
  Logged logged;
  TraceReader r(p, logged.log());
  EXPECT_EQ(r.header().fps, 0);  // unknown
  TraceFrame f;
  ASSERT_TRUE(r.Next(&f));
  EXPECT_DOUBLE_EQ(f.t, 0);            // -1e9 replaced (no fps: 0)
  ASSERT_EQ(f.detections.size(), 3u);  // the two pose-less ones and the good one
  EXPECT_FALSE(f.detections[0].pose.has_value());
  EXPECT_FALSE(f.detections[1].pose.has_value());
  EXPECT_EQ(f.detections[2].cls, 3);
  ASSERT_TRUE(f.detections[2].pose.has_value());
  EXPECT_TRUE(logged.lines.empty());  // nothing until the end
  EXPECT_FALSE(r.Next(&f));
  ASSERT_EQ(logged.lines.size(), 1u);
  const std::string& rep = logged.lines[0];
  EXPECT_NE(rep.find("range.jsonl: dropped 5 detections ("), std::string::npos) << rep;
  EXPECT_NE(rep.find("2 conf not in [0, 1]"), std::string::npos) << rep;
  EXPECT_NE(rep.find("1 class id outside [0, 1e6]"), std::string::npos) << rep;
  EXPECT_NE(rep.find("1 inverted or empty box"), std::string::npos) << rep;
  EXPECT_NE(rep.find("1 non-finite box"), std::string::npos) << rep;  // 1e300 as a float
  EXPECT_NE(rep.find("2 pose vectors (2 not probabilities)"), std::string::npos) << rep;
  EXPECT_NE(rep.find("1 frame time"), std::string::npos) << rep;
  EXPECT_EQ(r.dropped(), 8);
  EXPECT_FALSE(r.Next(&f));
  EXPECT_EQ(logged.lines.size(), 1u);  // reported once
}

// Abuse (issue 26): each of these was read without a word. The error names
// the file and line, and reading stops there (nothing is replayed).
TEST(Trace, RefusesTimeRunningBackwards) {
  const std::string p = TmpPath("backwards.jsonl");
  WriteFileAtomic(p, std::string(kHdr) + "{\"frame\": 1, \"t\": 94, \"detections\": []}\n" +
                         "{\"frame\": 2, \"t\": 0.1, \"detections\": []}\n");
  const std::string e = ErrorOf(p);
  EXPECT_NE(e.find("backwards.jsonl:3: frame 2: \"t\" 0.1 s after 94 s (time must not decrease)"),
            std::string::npos)
      << e;
  // Equal times are fine (a frame read twice by a decoder).
  WriteFileAtomic(p, std::string(kHdr) + "{\"frame\": 1, \"t\": 1, \"detections\": []}\n" +
                         "{\"frame\": 2, \"t\": 1, \"detections\": []}\n");
  EXPECT_EQ(ReadTrace(p).size(), 2u);
}

TEST(Trace, RefusesAbsurdFps) {
  const std::string p = TmpPath("fps.jsonl");
  for (const std::string fps : {"1e-300", "-5", "0.05", "1001", "\"30\""}) {
    WriteFileAtomic(p, "{\"doac_trace\": 1, \"width\": 100, \"height\": 100, \"fps\": " + fps +
                           "}\n{\"frame\": 100, \"detections\": []}\n");
    const std::string e = ErrorOf(p);
    EXPECT_NE(e.find("fps.jsonl:1: \"fps\": "), std::string::npos) << fps << ": " << e;
    EXPECT_NE(e.find("is not a frame rate in [0.1, 1000]"), std::string::npos) << e;
  }
  for (const std::string fps : {"0", "0.1", "1000", "29.97"}) {
    WriteFileAtomic(p, "{\"doac_trace\": 1, \"width\": 100, \"height\": 100, \"fps\": " + fps +
                           "}\n{\"frame\": 1, \"detections\": []}\n");
    EXPECT_EQ(ErrorOf(p), "") << fps;
  }
}

TEST(Trace, RefusesFrameSidesThatWrapOrAreOutOfRange) {
  const std::string p = TmpPath("size.jsonl");
  struct Case {
    std::string w, h, why;
  };
  const std::vector<Case> cases = {
      {"4294968576", "720", "\"width\": 4294968576 is too large"},  // 2^32 + 1280
      {"1280", "18446744073709551615", "\"height\": 18446744073709551615 is too large"},
      {"1", "1", "\"width\": 1 is too small"},
      {"1280", "15", "\"height\": 15 is too small"},
      {"-1280", "720", "\"width\": -1280 is too small"},
      {"16385", "720", "\"width\": 16385 is too large"},
      {"1280.5", "720", "\"width\": 1280.5 is not a frame side"},
      {"1280", "0", "give both \"width\" and \"height\" or neither"},
  };
  for (const Case& c : cases) {
    WriteFileAtomic(p, "{\"doac_trace\": 1, \"width\": " + c.w + ", \"height\": " + c.h +
                           ", \"fps\": 30}\n{\"frame\": 1, \"detections\": []}\n");
    const std::string e = ErrorOf(p);
    EXPECT_NE(e.find("size.jsonl:1: "), std::string::npos) << c.w << "x" << c.h << ": " << e;
    EXPECT_NE(e.find(c.why), std::string::npos) << c.w << "x" << c.h << ": " << e;
  }
  for (const auto& [w, h] : std::vector<std::pair<std::string, std::string>>{
           {"16", "16"}, {"16384", "16384"}, {"0", "0"}, {"3840", "2160"}}) {
    WriteFileAtomic(p, "{\"doac_trace\": 1, \"width\": " + w + ", \"height\": " + h +
                           "}\n{\"frame\": 1, \"detections\": []}\n");
    EXPECT_EQ(ErrorOf(p), "") << w << "x" << h;
  }
}

TEST(Trace, HugeVersionsAndFrameNumbersAreRefusedNotNarrowed) {
  // Found by fuzz/trace_read_fuzz (a version of 1e105 converted to int) and
  // issue 26 (frame 2^64-1 read as -1, "frames count from 1").
  const std::string p = TmpPath("huge.jsonl");
  WriteFileAtomic(p, "{\"doac_trace\": 1e105}\n{\"frame\": 1}\n");
  EXPECT_NE(ErrorOf(p).find("huge.jsonl:1: unsupported trace version 1e+105"), std::string::npos)
      << ErrorOf(p);
  WriteFileAtomic(p, "{\"doac_trace\": 1}\n{\"frame\": 18446744073709551615}\n");
  EXPECT_NE(ErrorOf(p).find("huge.jsonl:2: \"frame\" 18446744073709551615 is out of range"),
            std::string::npos)
      << ErrorOf(p);
}

}  // namespace
}  // namespace doac
