// How good one capture is for re-identification, as one number in [0, 1]
// that ranks the frames of one individual and flank (the exports keep the
// best K). The score is a product of five factors, each in [0, 1]:
//
//   size      = min(1, min(box w, h) / full_size_px)
//   sharpness = v / (v + sharpness_half), v = variance of the Laplacian of
//               the crop in grey, scaled so its shorter side is 256 px
//   pose      = the probability of the capture's pose (fused over the track)
//   edge      = edge_penalty when the box touches the frame edge, else 1
//   overlap   = 1 - the largest share of the box covered by another animal's box
//
//   score = size * sharpness * pose * edge * overlap
//
// Each factor is kept in the record so a reader can see why a frame ranked
// where it did.
#ifndef DOAC_MEDIA_CAPTURE_QUALITY_H_
#define DOAC_MEDIA_CAPTURE_QUALITY_H_

#include <opencv2/core.hpp>
#include <vector>

#include "core/config.h"
#include "core/types.h"

namespace doac {

// Section capture_quality.
struct QualityConfig {
  double full_size_px = 500;    // a box this big (shorter side) scores 1 on size
  double sharpness_half = 100;  // Laplacian variance scoring 0.5
  double edge_penalty = 0.5;    // factor for a box touching the frame edge
  double edge_margin_px = 2;    // "touching": within this of the edge
};
QualityConfig QualityConfigFromConfig(const Json& config);

struct QualityScore {
  double score = 0;
  double size = 0, sharpness = 0, pose = 0, edge = 1, overlap = 1;
  double laplacian_var = 0;  // the raw sharpness measure
};

// Variance of the Laplacian of `bgr_or_grey` (the crop), after scaling it so
// its shorter side is 256 px: comparable between crops of any size.
// 0 for an empty image.
double LaplacianVariance(const cv::Mat& bgr_or_grey);

// Scores the capture of `box` in `frame` (BGR; may be empty, then sharpness
// is unknown and counts 1). `others` are the other animals' boxes in the
// same frame; `pose_prob` the probability of the capture's pose.
QualityScore ScoreCapture(const cv::Mat& frame, const Box& box, int frame_w, int frame_h,
                          float pose_prob, const std::vector<Box>& others,
                          const QualityConfig& cfg);

// The record JSON of a score: {"score", "size", "sharpness", "pose",
// "edge", "overlap", "laplacian_var"}.
Json QualityJson(const QualityScore& q);
// Reads QualityJson's object back; throws doac::Error naming `where`.
QualityScore QualityFromJson(const Json& j, const std::string& where);

}  // namespace doac

#endif  // DOAC_MEDIA_CAPTURE_QUALITY_H_
