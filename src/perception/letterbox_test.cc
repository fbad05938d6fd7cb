#include "perception/letterbox.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <vector>

namespace doac {
namespace {

TEST(LetterboxTest, WideFramePadsTopAndBottomCentred) {
  const Letterbox lb = ComputeLetterbox(1920, 1080, 640);
  EXPECT_FLOAT_EQ(lb.gain, 1.f / 3.f);
  EXPECT_EQ(lb.new_w, 640);
  EXPECT_EQ(lb.new_h, 360);
  EXPECT_EQ(lb.left, 0);
  EXPECT_EQ(lb.top, 140);
}

TEST(LetterboxTest, OddPaddingPutsTheExtraPixelAfterTheImage) {
  // 1000x999 -> 640x639: 1 px of padding, round(0.5 - 0.1) = 0 before it.
  const Letterbox lb = ComputeLetterbox(1000, 999, 640);
  EXPECT_EQ(lb.new_h, 639);
  EXPECT_EQ(lb.top, 0);
  // 3 px: round(1.5 - 0.1) = 1 before, 2 after (ultralytics).
  const Letterbox lb3 = ComputeLetterbox(640, 637, 640);
  EXPECT_EQ(lb3.top, 1);
}

TEST(LetterboxTest, TallFramePadsLeftAndRight) {
  const Letterbox lb = ComputeLetterbox(720, 1280, 640);
  EXPECT_EQ(lb.new_w, 360);
  EXPECT_EQ(lb.new_h, 640);
  EXPECT_EQ(lb.left, 140);
  EXPECT_EQ(lb.top, 0);
}

TEST(LetterboxTest, ToSourceUndoesPaddingAndScaleAndClips) {
  const Letterbox lb = ComputeLetterbox(1280, 720, 640);  // gain 0.5, top 140
  const Box b = lb.ToSource(Box{270, 295, 370, 345});
  EXPECT_FLOAT_EQ(b.x1, 540);
  EXPECT_FLOAT_EQ(b.y1, 310);
  EXPECT_FLOAT_EQ(b.x2, 740);
  EXPECT_FLOAT_EQ(b.y2, 410);
  // A box reaching into the padding is clipped to the frame.
  const Box c = lb.ToSource(Box{-10, 100, 700, 600});
  EXPECT_FLOAT_EQ(c.x1, 0);
  EXPECT_FLOAT_EQ(c.y1, 0);
  EXPECT_FLOAT_EQ(c.x2, 1280);
  EXPECT_FLOAT_EQ(c.y2, 720);
}

TEST(LetterboxTest, ChwIsRgbZeroToOneWithGreyPadding) {
  // A 64x32 frame: blue left half, red right half (BGR order in OpenCV).
  cv::Mat img(32, 64, CV_8UC3, cv::Scalar(255, 0, 0));
  img(cv::Rect(32, 0, 32, 32)).setTo(cv::Scalar(0, 0, 255));
  const Letterbox lb = ComputeLetterbox(64, 32, 64);  // no resize, top = 16
  ASSERT_EQ(lb.top, 16);
  std::vector<float> chw(3 * 64 * 64, -1.f);
  LetterboxToChw(img, lb, chw.data());
  const auto at = [&](int c, int y, int x) { return chw[(c * 64 + y) * 64 + x]; };
  for (int c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(at(c, 0, 10), 114.f / 255.f);   // padding above
    EXPECT_FLOAT_EQ(at(c, 63, 50), 114.f / 255.f);  // padding below
  }
  EXPECT_FLOAT_EQ(at(0, 20, 10), 0.f);  // R of the blue half
  EXPECT_FLOAT_EQ(at(2, 20, 10), 1.f);  // B of the blue half
  EXPECT_FLOAT_EQ(at(0, 20, 50), 1.f);  // R of the red half
  EXPECT_FLOAT_EQ(at(2, 20, 50), 0.f);
}

TEST(LetterboxTest, InterleavedHoldsTheSameValuesPerPixel) {
  cv::Mat img(30, 50, CV_8UC3);
  cv::randu(img, 0, 255);
  const Letterbox lb = ComputeLetterbox(50, 30, 64);  // resized, padded
  std::vector<float> chw(3 * 64 * 64), hwc(3 * 64 * 64);
  LetterboxToChw(img, lb, chw.data());
  LetterboxToChw(img, lb, hwc.data(), PixelLayout::kInterleaved);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_FLOAT_EQ(hwc[(y * 64 + x) * 3 + c], chw[(c * 64 + y) * 64 + x]) << y << "," << x;
      }
    }
  }
}

}  // namespace
}  // namespace doac
