// Identifying one photo against a gallery: LNBNN scores per individual
// (identify/lnbnn.h), a spatial check of the best ones (identify/verify.h),
// and a calibrated score.
//
// The score is a logistic function of the verified inliers n and the LNBNN
// margin m (the individual's LNBNN score minus the best other individual's,
// over the larger of the two; in [-1, 1]):
//
//   score = 1 / (1 + exp(-(n - inlier_mid) / inlier_scale - margin_weight * m))
//
// It is 0.5 for an individual with `inlier_mid` inliers and no margin. The
// constants were chosen on the real-photo tests (docs/identify.md): the same
// giraffe under rotation, scale, blur and JPEG loss scores above 0.9, two
// different giraffes below 0.1. A match counts (`verified`) only with at
// least `min_inliers` inliers, whatever the score.
#ifndef DOAC_IDENTIFY_MATCHER_H_
#define DOAC_IDENTIFY_MATCHER_H_

#include <string>
#include <vector>

#include "identify/gallery.h"
#include "identify/verify.h"

namespace doac {

struct ScoreConfig {
  double inlier_mid = 40;
  double inlier_scale = 6;
  double margin_weight = 1.0;
};
// The calibrated score in [0, 1].
double CalibratedScore(int inliers, double margin, const ScoreConfig& cfg);

struct MatcherConfig {
  int k = 4;             // LNBNN neighbours per query descriptor (k+1 searched)
  int verify_top = 5;    // individuals, by LNBNN score, that get a spatial check
  int min_inliers = 40;  // a match needs at least this many
  VerifyConfig verify;
  ScoreConfig score;
};

struct Match {
  std::string individual;
  int photo = -1;     // the gallery photo that verified it (-1: none)
  double lnbnn = 0;   // LNBNN score
  double margin = 0;  // LNBNN margin over the best other individual
  int inliers = 0;
  double score = 0;  // calibrated, [0, 1]
  bool verified = false;
};

// The `top_k` best individuals for `query` of flank group `flank`, best
// first: verified individuals by score, then the rest by LNBNN score.
// `exclude` (when not empty) is left out, as if it were not in the gallery.
std::vector<Match> Identify(const Gallery& gallery, const Features& query, FlankGroup flank,
                            const MatcherConfig& cfg, int top_k, const std::string& exclude = "");

}  // namespace doac

#endif  // DOAC_IDENTIFY_MATCHER_H_
