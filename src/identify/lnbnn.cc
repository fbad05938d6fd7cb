#include "identify/lnbnn.h"

#include <algorithm>

namespace doac {

std::map<std::string, IndividualVotes> LnbnnScores(const Gallery& gallery,
                                                   const std::vector<std::vector<Neighbour>>& hits,
                                                   int k, const std::string& exclude) {
  const std::vector<GalleryPhoto>& photos = gallery.photos();
  std::map<std::string, IndividualVotes> out;
  std::vector<const Neighbour*> kept;
  std::vector<const std::string*> voted;
  for (size_t q = 0; q < hits.size(); ++q) {
    kept.clear();
    for (const Neighbour& n : hits[q]) {
      if (!exclude.empty() && photos[n.photo].individual == exclude) continue;
      kept.push_back(&n);
      if (static_cast<int>(kept.size()) == k + 1) break;
    }
    if (kept.size() < 2) continue;  // no normaliser
    const int voters = static_cast<int>(kept.size()) - 1;
    const float d_norm = kept[voters]->dist;
    voted.clear();
    for (int i = 0; i < voters; ++i) {  // nearest first: the first of X is X's best
      const std::string& ind = photos[kept[i]->photo].individual;
      if (std::find_if(voted.begin(), voted.end(),
                       [&](const std::string* s) { return *s == ind; }) != voted.end()) {
        continue;
      }
      voted.push_back(&ind);
      const float w = d_norm - kept[i]->dist;
      if (w <= 0) continue;
      IndividualVotes& v = out[ind];
      v.score += w;
      v.matches.push_back({static_cast<int>(q), kept[i]->photo, kept[i]->keypoint, w});
    }
  }
  return out;
}

}  // namespace doac
