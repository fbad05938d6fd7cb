#include "ui/overlay.h"

#include <gtest/gtest.h>

namespace doac::ui {
namespace {

TEST(Overlay, ScalesTheFrameAndDrawsTheTargetAndState) {
  LiveFrame f;
  f.width = 1920, f.height = 1080;
  f.out.state = MissionState::kApproach;
  f.out.has_target = true;
  f.out.target_box = {400, 200, 800, 600};
  PoseProbs p{};
  p[static_cast<int>(Pose::kLeft)] = 1.0f;
  f.out.pose_probs = p;
  f.out.pose_smooth = Pose::kLeft;
  const cv::Mat picture(1080, 1920, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat img = DrawOverlay(f, picture, 960);
  ASSERT_EQ(img.cols, 960);
  ASSERT_EQ(img.rows, 540);
  // The target's box (scaled by 1/2) is green on its left edge.
  const cv::Vec3b edge = img.at<cv::Vec3b>(200, 200);
  EXPECT_GT(edge[1], 150);
  EXPECT_LT(edge[2], 120);
  EXPECT_EQ(cv::countNonZero(picture.reshape(1)), 0);  // the input is untouched
  // A frame with no picture still shows its overlays on a dark canvas.
  const cv::Mat blank = DrawOverlay(f, cv::Mat(), 480);
  EXPECT_EQ(blank.cols, 480);
  EXPECT_EQ(blank.rows, 270);
  EXPECT_GT(blank.at<cv::Vec3b>(100, 100)[1], 150);
}

}  // namespace
}  // namespace doac::ui
