// Which photos may be compared at all. Coat patterns differ between the two
// sides of an animal, so a left flank is never matched against a right one:
//
//   left   left, front-left, back-left     right  right, front-right, back-right
//   front  front                           back   back
//   any    a photo whose flank is unknown
//
// A query of a known group is compared with gallery photos of that group and
// of "any"; a query of "any" is compared with every group.
#ifndef DOAC_IDENTIFY_FLANK_GROUP_H_
#define DOAC_IDENTIFY_FLANK_GROUP_H_

#include <optional>
#include <string>
#include <vector>

#include "core/types.h"

namespace doac {

enum class FlankGroup : int { kAny = 0, kLeft, kRight, kFront, kBack };
constexpr int kNumFlankGroups = 5;

// The group of a pose; nullopt (no flank known) is kAny.
FlankGroup FlankGroupOf(std::optional<Pose> pose);
// "any", "left", "right", "front", "back".
const char* FlankGroupName(FlankGroup g);
// A group name or any pose name (ParsePose); nullopt for anything else.
std::optional<FlankGroup> ParseFlankGroup(const std::string& word);
// The gallery groups a query of group `g` is compared with.
std::vector<FlankGroup> ComparableGroups(FlankGroup g);

}  // namespace doac

#endif  // DOAC_IDENTIFY_FLANK_GROUP_H_
