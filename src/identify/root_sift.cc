#include "identify/root_sift.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/error.h"

namespace doac {

void ToRootSift(cv::Mat* d) {
  for (int r = 0; r < d->rows; ++r) {
    float* row = d->ptr<float>(r);
    double l1 = 0;
    for (int c = 0; c < d->cols; ++c) l1 += std::abs(row[c]);
    const double inv = l1 > 0 ? 1.0 / l1 : 0.0;
    for (int c = 0; c < d->cols; ++c)
      row[c] = static_cast<float>(std::sqrt(std::abs(row[c]) * inv));
  }
}

Features ExtractRootSift(const cv::Mat& image, const cv::Rect& box, const FeatureConfig& cfg,
                         const std::string& where) {
  if (image.empty()) throw Error(where + ": the image is empty");
  const cv::Rect whole(0, 0, image.cols, image.rows);
  const cv::Rect b = box.area() > 0 ? (box & whole) : whole;
  if (b.area() <= 0) throw Error(where + ": the box lies outside the image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image(b), grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image(b), grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image(b);
  }
  const double s = static_cast<double>(cfg.chip_side) / std::max(b.width, b.height);
  Features f;
  f.chip = cv::Size(std::max(1, static_cast<int>(std::lround(b.width * s))),
                    std::max(1, static_cast<int>(std::lround(b.height * s))));
  cv::Mat chip;
  cv::resize(grey, chip, f.chip, 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(cfg.max_keypoints, 3, cfg.contrast);
  sift->detectAndCompute(chip, cv::noArray(), f.keypoints, f.descriptors);
  if (f.descriptors.empty()) f.descriptors = cv::Mat(0, 128, CV_32F);
  ToRootSift(&f.descriptors);
  return f;
}

}  // namespace doac
