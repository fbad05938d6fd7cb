// Local naive-Bayes nearest-neighbour scores (LNBNN; McCann and Lowe, CVPR
// 2012, as HotSpotter uses them: Crall et al., WACV 2013).
//
// For each query descriptor take its k+1 nearest gallery descriptors. The
// (k+1)-th distance d_norm says how far "background" lies for this
// descriptor. Each individual X among the first k neighbours gains
// d_norm - d_X, where d_X is the distance of X's nearest one (one vote per
// individual per query descriptor). An individual's score is the sum over the
// query's descriptors: distinctive descriptors that only X explains score
// high, descriptors common to every coat score near zero.
#ifndef DOAC_IDENTIFY_LNBNN_H_
#define DOAC_IDENTIFY_LNBNN_H_

#include <map>
#include <string>
#include <vector>

#include "identify/gallery.h"

namespace doac {

// One query keypoint voting for one gallery keypoint.
struct Correspondence {
  int query_kp = -1;
  int photo = -1;
  int gallery_kp = -1;
  float weight = 0;  // d_norm - d
};

struct IndividualVotes {
  double score = 0;
  std::vector<Correspondence> matches;  // every vote the individual got
};

// The LNBNN score of every individual that got a vote, from `hits` (per
// query descriptor, nearest first, as Gallery::Search gives them; at least
// k+1 each for a full vote). Neighbours of `exclude` (when not empty) are
// skipped as if absent: a query's own individual when queries are matched
// against each other.
std::map<std::string, IndividualVotes> LnbnnScores(const Gallery& gallery,
                                                   const std::vector<std::vector<Neighbour>>& hits,
                                                   int k, const std::string& exclude = "");

}  // namespace doac

#endif  // DOAC_IDENTIFY_LNBNN_H_
