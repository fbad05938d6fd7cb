#include "identify/flank_group.h"

namespace doac {

FlankGroup FlankGroupOf(std::optional<Pose> pose) {
  if (!pose) return FlankGroup::kAny;
  switch (*pose) {
    case Pose::kLeft:
    case Pose::kFrontLeft:
    case Pose::kBackLeft:
      return FlankGroup::kLeft;
    case Pose::kRight:
    case Pose::kFrontRight:
    case Pose::kBackRight:
      return FlankGroup::kRight;
    case Pose::kFront:
      return FlankGroup::kFront;
    case Pose::kBack:
      return FlankGroup::kBack;
  }
  return FlankGroup::kAny;
}

const char* FlankGroupName(FlankGroup g) {
  static const char* const kNames[kNumFlankGroups] = {"any", "left", "right", "front", "back"};
  return kNames[static_cast<int>(g)];
}

std::optional<FlankGroup> ParseFlankGroup(const std::string& word) {
  if (word == "any") return FlankGroup::kAny;
  if (const auto p = ParsePose(word)) return FlankGroupOf(p);
  return std::nullopt;
}

std::vector<FlankGroup> ComparableGroups(FlankGroup g) {
  if (g != FlankGroup::kAny) return {g, FlankGroup::kAny};
  std::vector<FlankGroup> all;
  for (int i = 0; i < kNumFlankGroups; ++i) all.push_back(static_cast<FlankGroup>(i));
  return all;
}

}  // namespace doac
