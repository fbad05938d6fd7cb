// From a classifier's own class order to doac's canonical poses (torch-free).
//
// A pose model lists one name per logit. Each of the 8 canonical poses
// (core/types.h) must appear exactly once (spelling per ParsePose: "Front_Left"
// is front-left); names listed in `extra_classes` (e.g. "occluded",
// "negative") are allowed as well. Softmax runs over ALL logits; the extra
// classes are then dropped and the 8 pose probabilities renormalised to sum
// to 1, so PoseProbs always means "which pose, given it is an animal pose".
#ifndef DOAC_PERCEPTION_POSE_MAPPING_H_
#define DOAC_PERCEPTION_POSE_MAPPING_H_

#include <string>
#include <vector>

#include "core/types.h"

namespace doac {

struct PoseMapping {
  // For each logit: the canonical pose index 0..7, or -1 for an extra class.
  std::vector<int> pose_of_logit;
  int num_logits() const { return static_cast<int>(pose_of_logit.size()); }
};

// Throws doac::Error "<origin>: ..." for an unknown name, a duplicate, an
// extra class that is not in `names`, or a missing canonical pose.
PoseMapping BuildPoseMapping(const std::vector<std::string>& names,
                             const std::vector<std::string>& extra_classes,
                             const std::string& origin);

// Softmax over `logits` (mapping.num_logits() values), extra classes dropped,
// renormalised over the 8 canonical poses. Any non-finite logit gives "no
// pose": every entry NaN (not probabilities, so PerceptionSanitizer drops it
// and counts it).
PoseProbs LogitsToPoseProbs(const float* logits, const PoseMapping& mapping);

}  // namespace doac

#endif  // DOAC_PERCEPTION_POSE_MAPPING_H_
