#include "core/types.h"

#include <algorithm>
#include <cctype>

namespace doac {

Box Box::Clipped(int width, int height) const {
  Box b;
  b.x1 = std::clamp(x1, 0.f, static_cast<float>(width));
  b.x2 = std::clamp(x2, 0.f, static_cast<float>(width));
  b.y1 = std::clamp(y1, 0.f, static_cast<float>(height));
  b.y2 = std::clamp(y2, 0.f, static_cast<float>(height));
  return b;
}

float IntersectionArea(const Box& a, const Box& b) {
  const float iw = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const float ih = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  return iw > 0 && ih > 0 ? iw * ih : 0.f;
}

float IoU(const Box& a, const Box& b) {
  const float inter = IntersectionArea(a, b);
  if (inter <= 0) return 0.f;
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.f;
}

namespace {
constexpr const char* kPoseNames[kNumPoses] = {"front", "front-left", "left",  "back-left",
                                               "back",  "back-right", "right", "front-right"};
}  // namespace

const char* PoseName(Pose p) { return kPoseNames[static_cast<int>(p) & 7]; }

std::optional<Pose> ParsePose(const std::string& name) {
  std::string n;
  for (char c : name) {
    if (c == '_' || c == ' ') c = '-';
    n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  for (int i = 0; i < kNumPoses; ++i) {
    if (n == kPoseNames[i]) return static_cast<Pose>(i);
  }
  return std::nullopt;
}

Pose MirrorPose(Pose p) {
  // Canonical order goes around the animal; mirroring reflects the circle
  // about the front-back axis: i -> (8 - i) mod 8.
  return static_cast<Pose>((kNumPoses - static_cast<int>(p)) % kNumPoses);
}

const std::array<Pose, kNumPoses>& AllPoses() {
  static const std::array<Pose, kNumPoses> all = {
      Pose::kFront, Pose::kFrontLeft, Pose::kLeft,  Pose::kBackLeft,
      Pose::kBack,  Pose::kBackRight, Pose::kRight, Pose::kFrontRight};
  return all;
}

Pose ArgMax(const PoseProbs& p) {
  int best = 0;
  for (int i = 1; i < kNumPoses; ++i) {
    if (p[i] > p[best]) best = i;
  }
  return static_cast<Pose>(best);
}

}  // namespace doac
