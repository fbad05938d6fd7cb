#include "run/frame_source.h"

namespace doac {

cv::Mat CropOfBox(const cv::Mat& image, const Box& box) {
  if (image.empty()) return cv::Mat();
  const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(box.x1), static_cast<int>(box.y1)),
                              cv::Point(static_cast<int>(box.x2), static_cast<int>(box.y2))) &
                     cv::Rect(0, 0, image.cols, image.rows);
  return r.area() > 0 ? image(r) : cv::Mat();
}

cv::Mat FrameSource::ImageIn(int64_t frame_idx, const Box& box) {
  return CropOfBox(ImageOf(frame_idx), box).clone();
}

}  // namespace doac
