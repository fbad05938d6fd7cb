#include "media/capture_quality.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace doac {
namespace {

// A frame with a checkerboard (sharp) or its blurred copy in the box.
cv::Mat Frame(bool sharp) {
  cv::Mat f(1080, 1920, CV_8UC3, cv::Scalar(90, 110, 100));
  cv::Mat roi = f(cv::Rect(600, 300, 600, 600));
  for (int y = 0; y < roi.rows; ++y)
    for (int x = 0; x < roi.cols; ++x)
      if (((x / 20) + (y / 20)) % 2) roi.at<cv::Vec3b>(y, x) = cv::Vec3b(230, 230, 230);
  if (!sharp) cv::GaussianBlur(roi, roi, cv::Size(0, 0), 8);
  return f;
}

const Box kBox{600, 300, 1200, 900};

TEST(CaptureQuality, SharpBeatsBlurred) {
  const QualityConfig cfg;
  const QualityScore a = ScoreCapture(Frame(true), kBox, 1920, 1080, 0.9f, {}, cfg);
  const QualityScore b = ScoreCapture(Frame(false), kBox, 1920, 1080, 0.9f, {}, cfg);
  EXPECT_GT(a.laplacian_var, 10 * b.laplacian_var);
  EXPECT_GT(a.sharpness, b.sharpness);
  EXPECT_GT(a.score, b.score);
  EXPECT_DOUBLE_EQ(a.size, 1.0);  // 600 px >= 500
  EXPECT_DOUBLE_EQ(a.edge, 1.0);
  EXPECT_DOUBLE_EQ(a.overlap, 1.0);
  EXPECT_NEAR(a.score, a.sharpness * 0.9, 1e-6);
}

TEST(CaptureQuality, LaplacianVarianceIsScaleFree) {
  const cv::Mat crop = Frame(true)(cv::Rect(600, 300, 600, 600)).clone();
  cv::Mat half;
  cv::resize(crop, half, cv::Size(300, 300), 0, 0, cv::INTER_AREA);
  const double a = LaplacianVariance(crop), b = LaplacianVariance(half);
  EXPECT_NEAR(a / b, 1.0, 0.35);
  EXPECT_EQ(LaplacianVariance(cv::Mat()), 0.0);
}

TEST(CaptureQuality, SizePoseEdgeAndOverlapEachLowerTheScore) {
  const QualityConfig cfg;
  const cv::Mat f = Frame(true);
  const double base = ScoreCapture(f, kBox, 1920, 1080, 1.0f, {}, cfg).score;
  const Box small{700, 400, 950, 650};  // 250 px: half the full size
  const QualityScore s = ScoreCapture(f, small, 1920, 1080, 1.0f, {}, cfg);
  EXPECT_DOUBLE_EQ(s.size, 0.5);
  EXPECT_NEAR(ScoreCapture(f, kBox, 1920, 1080, 0.5f, {}, cfg).score, 0.5 * base, 1e-9);
  const Box at_edge{0, 300, 600, 900};
  EXPECT_DOUBLE_EQ(ScoreCapture(f, at_edge, 1920, 1080, 1.0f, {}, cfg).edge, 0.5);
  // Another animal's box covers a quarter of this one.
  const Box other{900, 600, 1500, 1200};
  const QualityScore o = ScoreCapture(f, kBox, 1920, 1080, 1.0f, {other}, cfg);
  EXPECT_NEAR(o.overlap, 0.75, 1e-6);
  EXPECT_NEAR(o.score, 0.75 * base, 1e-6);
}

TEST(CaptureQuality, WithoutPixelsSharpnessIsNeutral) {
  const QualityScore q = ScoreCapture(cv::Mat(), kBox, 1920, 1080, 0.8f, {}, QualityConfig());
  EXPECT_DOUBLE_EQ(q.sharpness, 1.0);
  EXPECT_NEAR(q.score, 0.8, 1e-6);
}

TEST(CaptureQuality, JsonRoundTripAndConfig) {
  const QualityScore q = ScoreCapture(Frame(true), kBox, 1920, 1080, 0.7f, {}, QualityConfig());
  const QualityScore r = QualityFromJson(QualityJson(q), "q");
  EXPECT_DOUBLE_EQ(r.score, q.score);
  EXPECT_DOUBLE_EQ(r.laplacian_var, q.laplacian_var);
  EXPECT_THROW(QualityFromJson(Json{{"size", 1}}, "q"), Error);
  EXPECT_THROW(QualityFromJson(Json{{"score", "high"}}, "q"), Error);
  const Json cfg = ParseConfigText("capture_quality: {full_size_px: 250}", "t");
  EXPECT_DOUBLE_EQ(QualityConfigFromConfig(cfg).full_size_px, 250);
  EXPECT_THROW(QualityConfigFromConfig(ParseConfigText("capture_quality: {edge_penalty: 2}", "t")),
               Error);
}

}  // namespace
}  // namespace doac
