#include "perception/pose_mapping.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace doac {

PoseMapping BuildPoseMapping(const std::vector<std::string>& names,
                             const std::vector<std::string>& extra_classes,
                             const std::string& origin) {
  for (const auto& e : extra_classes) {
    if (std::find(names.begin(), names.end(), e) == names.end())
      throw Error(origin + ": extra class \"" + e + "\" is not one of the class names");
  }
  PoseMapping m;
  std::vector<int> seen(kNumPoses, 0);
  for (const auto& n : names) {
    if (std::count(names.begin(), names.end(), n) > 1)
      throw Error(origin + ": class name \"" + n + "\" appears twice");
    if (std::find(extra_classes.begin(), extra_classes.end(), n) != extra_classes.end()) {
      m.pose_of_logit.push_back(-1);
      continue;
    }
    const auto p = ParsePose(n);
    if (!p) {
      throw Error(origin + ": unknown pose class \"" + n +
                  "\" (expected front, front-left, left, back-left, back, back-right, right, "
                  "front-right, or list it under extra_classes)");
    }
    const int i = static_cast<int>(*p);
    if (seen[i]++) throw Error(origin + ": pose " + PoseName(*p) + " appears twice");
    m.pose_of_logit.push_back(i);
  }
  for (int i = 0; i < kNumPoses; ++i) {
    if (!seen[i])
      throw Error(origin + ": class names lack pose \"" + PoseName(static_cast<Pose>(i)) + "\"");
  }
  return m;
}

PoseProbs LogitsToPoseProbs(const float* logits, const PoseMapping& mapping) {
  const int k = mapping.num_logits();
  // A NaN or infinite logit says nothing (the softmax of it was a uniform
  // pose that looked like an answer): no pose, all NaN, which the sanitizer
  // drops and reports like any pose vector that is not probabilities.
  for (int i = 0; i < k; ++i) {
    if (!std::isfinite(logits[i])) {
      PoseProbs none;
      none.fill(std::numeric_limits<float>::quiet_NaN());
      return none;
    }
  }
  float mx = logits[0];
  for (int i = 1; i < k; ++i) mx = std::max(mx, logits[i]);
  PoseProbs p{};
  double sum = 0;
  // The softmax denominator over all logits cancels in the renormalisation
  // over poses, so only the pose terms are needed.
  for (int i = 0; i < k; ++i) {
    const int pose = mapping.pose_of_logit[i];
    if (pose < 0) continue;
    const double e = std::exp(static_cast<double>(logits[i]) - mx);
    p[pose] = static_cast<float>(e);
    sum += e;
  }
  for (auto& v : p) v = sum > 0 ? static_cast<float>(v / sum) : 1.f / kNumPoses;
  return p;
}

}  // namespace doac
