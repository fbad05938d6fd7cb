// RootSIFT features of one animal (Arandjelovic and Zisserman, CVPR 2012):
// OpenCV's SIFT keypoints and descriptors, each descriptor L1-normalised and
// square-rooted, so that the Euclidean distance between two of them is the
// Hellinger distance between the original histograms. Every descriptor has
// unit L2 norm, so distances lie in [0, sqrt(2)].
//
// The animal's box is first resized to a chip whose longer side is
// `chip_side` pixels (HotSpotter's chip normalisation): the same animal seen
// from near and from far gives keypoints at the same chip scale, and the
// cost of one extraction is bounded.
#ifndef DOAC_IDENTIFY_ROOT_SIFT_H_
#define DOAC_IDENTIFY_ROOT_SIFT_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace doac {

struct FeatureConfig {
  int chip_side = 400;      // longer side of the chip, pixels
  int max_keypoints = 500;  // strongest SIFT keypoints kept (0 = all)
  double contrast = 0.03;   // SIFT contrastThreshold (OpenCV default 0.04)
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;  // in chip pixels
  cv::Mat descriptors;                  // CV_32F, one RootSIFT row per keypoint
  cv::Size chip;                        // the chip's size
  int size() const { return static_cast<int>(keypoints.size()); }
};

// Features inside `box` of `image` (BGR or grey; an empty box means the whole
// image; the box is clipped to the image). Throws doac::Error when nothing of
// the box is left or the image is empty. `where` names the photo in messages.
Features ExtractRootSift(const cv::Mat& image, const cv::Rect& box, const FeatureConfig& cfg,
                         const std::string& where);

// SIFT descriptors (rows, CV_32F) made RootSIFT in place.
void ToRootSift(cv::Mat* descriptors);

}  // namespace doac

#endif  // DOAC_IDENTIFY_ROOT_SIFT_H_
