#include "core/sanitize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace doac {
namespace {

Detection Det(float x1, float y1, float x2, float y2, float conf, int cls = 0) {
  Detection d;
  d.box = {x1, y1, x2, y2};
  d.conf = conf;
  d.cls = cls;
  return d;
}

TEST(PerceptionSanitizer, DropsWhatCannotBeAnAnimalAndReportsOnce) {
  std::vector<std::string> logged;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  {
    PerceptionSanitizer s("detector yolo.pt", [&](const std::string& l) { logged.push_back(l); });
    std::vector<Detection> dets = {
        Det(10, 10, 50, 50, 0.9f),     // kept
        Det(nan, 10, 50, 50, 0.9f),    // non-finite box
        Det(10, 10, inf, 50, 0.9f),    // non-finite box
        Det(50, 10, 10, 50, 0.9f),     // inverted
        Det(10, 10, 10, 50, 0.9f),     // empty
        Det(10, 10, 5e6f, 50, 0.9f),   // absurd
        Det(10, 10, 50, 50, 55.f),     // conf
        Det(10, 10, 50, 50, -3.f),     // conf
        Det(10, 10, 50, 50, nan),      // conf
        Det(10, 10, 50, 50, 0.5f, -1)  // class
    };
    Detection bad_pose = Det(20, 20, 60, 60, 0.8f, 2);
    bad_pose.pose = PoseProbs{-1, 1, 1, 0, 0, 0, 0, 0};
    dets.push_back(bad_pose);
    Detection good_pose = Det(30, 30, 70, 70, 0.7f, 1);
    good_pose.pose = PoseProbs{0, 0, 0.25f, 0.75f, 0, 0, 0, 0};
    dets.push_back(good_pose);
    s.Clean(&dets, 100, 100);
    ASSERT_EQ(dets.size(), 3u);
    EXPECT_FLOAT_EQ(dets[0].box.x2, 50);
    EXPECT_EQ(dets[1].cls, 2);
    EXPECT_FALSE(dets[1].pose.has_value());  // detection kept, pose dropped
    EXPECT_TRUE(dets[2].pose.has_value());
    EXPECT_EQ(s.dropped(), 10);
    EXPECT_TRUE(logged.empty());  // reported once, at the end
    s.ReportOnce();
    ASSERT_EQ(logged.size(), 1u);
    EXPECT_EQ(logged[0],
              "detector yolo.pt: dropped 9 detections (1 absurd box, 3 conf not in [0, 1], 2 "
              "inverted or empty box, 1 negative class id, 2 non-finite box) and 1 pose vector "
              "(1 not probabilities)");
  }
  EXPECT_EQ(logged.size(), 1u);  // the destructor does not repeat it
}

TEST(PerceptionSanitizer, NothingDroppedSaysNothing) {
  std::vector<std::string> logged;
  {
    PerceptionSanitizer s("x", [&](const std::string& l) { logged.push_back(l); });
    std::vector<Detection> dets = {Det(0, 0, 3840, 2160, 1.f), Det(-5, -5, 10, 10, 0.f)};
    s.Clean(&dets, 3840, 2160);  // a box may reach past the frame edge
    EXPECT_EQ(dets.size(), 2u);
  }
  EXPECT_TRUE(logged.empty());
}

TEST(PerceptionSanitizer, DestructorReportsWhatWasNotReported) {
  std::vector<std::string> logged;
  {
    PerceptionSanitizer s("t.jsonl", [&](const std::string& l) { logged.push_back(l); });
    s.Count("frame time", "negative");
  }
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0], "t.jsonl: dropped 1 frame time (1 negative)");
}

}  // namespace
}  // namespace doac
