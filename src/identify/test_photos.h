// Real animals for the identify tests: the three reticulated giraffes of
// ../shared/data/aerial/mixed_herd6.jpg (5472x3078, CC-BY-4.0 Imageomics
// Institute, see its ATTRIBUTION.md), their boxes found by eye, and the same
// crops rotated, scaled, blurred and JPEG-compressed as a drone would see
// them on another pass. Tests include gtest themselves; the benchmark uses
// the photos without it.
#ifndef DOAC_IDENTIFY_TEST_PHOTOS_H_
#define DOAC_IDENTIFY_TEST_PHOTOS_H_

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace doac::test {

inline std::string AerialPath(const std::string& name) {
  return (std::filesystem::path(DOAC_SOURCE_DIR) / ".." / "shared" / "data" / "aerial" / name)
      .string();
}

// The herd photo, read once; empty when the shared data is not checked out.
inline const cv::Mat& HerdPhoto() {
  static const cv::Mat img = cv::imread(AerialPath("mixed_herd6.jpg"));
  return img;
}

// Giraffe boxes in mixed_herd6.jpg: the one standing in front (side view,
// head right), the one left of the big bush and the one right of it (both
// head left, three-quarter views).
inline const std::vector<cv::Rect>& GiraffeBoxes() {
  static const std::vector<cv::Rect> boxes = {
      {2740, 2440, 350, 295}, {2530, 1918, 175, 242}, {3435, 1882, 155, 258}};
  return boxes;
}

// Patches of ground and bush of the same photo, giraffe-sized: what a
// detector's false positives and a gallery's other entries look like.
inline const std::vector<cv::Rect>& GroundBoxes() {
  static const std::vector<cv::Rect> boxes = {{600, 2300, 300, 260},
                                              {1500, 2600, 300, 260},
                                              {4200, 2500, 300, 260},
                                              {4600, 1500, 300, 260},
                                              {1200, 1500, 300, 260}};
  return boxes;
}

// The crop of `box` after rotating the whole photo by `deg` degrees about the
// box centre and scaling it by `scale`: the animal as a second pass sees it,
// with the same margin of background around it.
inline cv::Mat Viewed(const cv::Mat& photo, const cv::Rect& box, double deg, double scale) {
  const cv::Point2f c(box.x + box.width / 2.f, box.y + box.height / 2.f);
  // Work on a region around the box, big enough for the rotation.
  const int r = static_cast<int>(std::max(box.width, box.height) * 1.2);
  const cv::Rect region =
      cv::Rect(static_cast<int>(c.x) - r, static_cast<int>(c.y) - r, 2 * r, 2 * r) &
      cv::Rect(0, 0, photo.cols, photo.rows);
  const cv::Point2f lc(c.x - region.x, c.y - region.y);
  cv::Mat m = cv::getRotationMatrix2D(lc, deg, scale);
  cv::Mat out;
  cv::warpAffine(photo(region), out, m, region.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const cv::Size s(static_cast<int>(box.width * scale), static_cast<int>(box.height * scale));
  const cv::Rect b = cv::Rect(static_cast<int>(lc.x - s.width / 2.f),
                              static_cast<int>(lc.y - s.height / 2.f), s.width, s.height) &
                     cv::Rect(0, 0, out.cols, out.rows);
  return out(b).clone();
}

inline cv::Mat Blurred(const cv::Mat& img, double sigma) {
  cv::Mat out;
  cv::GaussianBlur(img, out, cv::Size(), sigma);
  return out;
}

inline cv::Mat Jpeg(const cv::Mat& img, int quality) {
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(buf, cv::IMREAD_COLOR);
}

}  // namespace doac::test

// These tests are about real photos: without them they fail, naming the file.
#define DOAC_NEED_HERD_PHOTO()                    \
  ASSERT_FALSE(::doac::test::HerdPhoto().empty()) \
      << "cannot read " << ::doac::test::AerialPath("mixed_herd6.jpg")

#endif  // DOAC_IDENTIFY_TEST_PHOTOS_H_
