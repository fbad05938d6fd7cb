#include "identify/verify.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>

namespace doac {

Verification Verify(const Features& query, const Gallery& gallery,
                    const std::vector<Correspondence>& votes, const VerifyConfig& cfg) {
  // Per photo, one vote per gallery keypoint (the heaviest).
  std::map<int, std::map<int, const Correspondence*>> by_photo;
  for (const Correspondence& c : votes) {
    const Correspondence*& slot = by_photo[c.photo][c.gallery_kp];
    if (!slot || c.weight > slot->weight) slot = &c;
  }
  Verification best;
  for (const auto& [photo, by_kp] : by_photo) {
    const int n = static_cast<int>(by_kp.size());
    if (n < std::max(4, cfg.min_votes) || n <= best.inliers) continue;
    const Features& g = gallery.photos()[photo].features;
    std::vector<cv::Point2f> src, dst;
    for (const auto& [kp, c] : by_kp) {
      src.push_back(query.keypoints[c->query_kp].pt);
      dst.push_back(g.keypoints[kp].pt);
    }
    const double side = std::max(std::max(query.chip.width, query.chip.height), 1);
    std::vector<unsigned char> mask;
    const cv::Mat h =
        cv::findHomography(src, dst, cv::RANSAC, cfg.ransac_frac * side, mask, cfg.ransac_iters);
    if (h.empty()) continue;
    const double det =
        h.at<double>(0, 0) * h.at<double>(1, 1) - h.at<double>(0, 1) * h.at<double>(1, 0);
    if (!(det > 1.0 / cfg.max_area_ratio && det < cfg.max_area_ratio)) continue;
    const int inliers = static_cast<int>(std::count(mask.begin(), mask.end(), 1));
    if (inliers > best.inliers) best = {photo, inliers};
  }
  return best;
}

}  // namespace doac
