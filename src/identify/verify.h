// Spatial verification: votes that agree on one geometry. LNBNN votes come
// from single descriptors and a few of them land on the wrong animal by
// chance; the votes of the right animal map the query's coat onto one
// gallery photo by one plane projection. For each gallery photo of an
// individual, a RANSAC homography (cv::findHomography) is fitted to that
// photo's votes; its inliers are the evidence. A homography that mirrors the
// image or shrinks or grows area by more than `max_area_ratio` is no match
// (chips are normalised in size; a mirror image is the other flank).
#ifndef DOAC_IDENTIFY_VERIFY_H_
#define DOAC_IDENTIFY_VERIFY_H_

#include <vector>

#include "identify/gallery.h"
#include "identify/lnbnn.h"

namespace doac {

struct VerifyConfig {
  double ransac_frac = 0.02;    // RANSAC reprojection threshold, fraction of the chip side
  double max_area_ratio = 6.0;  // |det| of the homography's linear part within [1/r, r]
  int ransac_iters = 500;       // RANSAC's most hypotheses per photo
  // A photo with fewer votes than this is not fitted (it could not reach the
  // inliers a match needs): 0 inliers. The matcher sets it to min_inliers.
  int min_votes = 4;
};

struct Verification {
  int photo = -1;  // the gallery photo with the most inliers; -1 when none fits
  int inliers = 0;
};

// The best-fitting photo among those that `votes` point at.
Verification Verify(const Features& query, const Gallery& gallery,
                    const std::vector<Correspondence>& votes, const VerifyConfig& cfg);

}  // namespace doac

#endif  // DOAC_IDENTIFY_VERIFY_H_
