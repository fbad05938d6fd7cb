// "Did you mean ...?" for names typed by a user: configuration keys,
// subcommands, flags.
//
//   ClosestName("saftey.max_speed_mps", keys)  -> "safety.max_speed_mps"
//   ClosestName("mavlink", commands)            -> "mavlink-selftest"
#ifndef DOAC_CORE_CLOSEST_NAME_H_
#define DOAC_CORE_CLOSEST_NAME_H_

#include <limits>
#include <string>
#include <vector>

namespace doac {

// Edit distance (insertions, deletions, substitutions and swaps of two
// neighbouring characters each count 1). With `bound`: any distance above
// it is returned as bound + 1, found without filling the whole table.
int EditDistance(const std::string& a, const std::string& b,
                 int bound = std::numeric_limits<int>::max() - 1);

// The candidate a user most likely meant by `typed`, or "" when none is close:
// a candidate that starts with `typed` (at least 3 characters), else the one
// with the smallest edit distance, if that is at most a third of its length
// (and at least 2). Ties go to the earlier candidate.
std::string ClosestName(const std::string& typed, const std::vector<std::string>& candidates);

}  // namespace doac

#endif  // DOAC_CORE_CLOSEST_NAME_H_
