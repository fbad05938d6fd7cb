#include "identify/matcher.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "identify/lnbnn.h"

namespace doac {

double CalibratedScore(int inliers, double margin, const ScoreConfig& cfg) {
  const double z = (inliers - cfg.inlier_mid) / cfg.inlier_scale +
                   cfg.margin_weight * std::clamp(margin, -1.0, 1.0);
  return 1.0 / (1.0 + std::exp(-z));
}

std::vector<Match> Identify(const Gallery& gallery, const Features& query, FlankGroup flank,
                            const MatcherConfig& cfg, int top_k, const std::string& exclude) {
  // LNBNN per group searched; an individual keeps its best group.
  std::map<std::string, IndividualVotes> votes;
  std::vector<std::vector<Neighbour>> hits;
  // When excluding, search deeper so that k+1 others usually remain.
  const int depth = cfg.k + 1 + (exclude.empty() ? 0 : 2 * (cfg.k + 1));
  for (FlankGroup g : ComparableGroups(flank)) {
    if (gallery.descriptors(g) == 0) continue;
    gallery.Search(g, query.descriptors, depth, &hits);
    for (auto& [ind, v] : LnbnnScores(gallery, hits, cfg.k, exclude)) {
      IndividualVotes& best = votes[ind];
      if (v.score > best.score) best = std::move(v);
    }
  }
  std::vector<Match> ranked;
  for (const auto& [ind, v] : votes) {
    Match m;
    m.individual = ind;
    m.lnbnn = v.score;
    ranked.push_back(m);
  }
  std::sort(ranked.begin(), ranked.end(), [](const Match& a, const Match& b) {
    return a.lnbnn != b.lnbnn ? a.lnbnn > b.lnbnn : a.individual < b.individual;
  });
  for (size_t i = 0; i < ranked.size(); ++i) {
    Match& m = ranked[i];
    const double other = i == 0 ? (ranked.size() > 1 ? ranked[1].lnbnn : 0.0) : ranked[0].lnbnn;
    m.margin = (m.lnbnn - other) / std::max({m.lnbnn, other, 1e-9});
    if (static_cast<int>(i) < cfg.verify_top) {
      VerifyConfig vc = cfg.verify;
      vc.min_votes = std::max(vc.min_votes, cfg.min_inliers);
      const Verification v = Verify(query, gallery, votes[m.individual].matches, vc);
      m.photo = v.photo;
      m.inliers = v.inliers;
    }
    m.verified = m.inliers >= cfg.min_inliers;
    m.score = CalibratedScore(m.inliers, m.margin, cfg.score);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Match& a, const Match& b) {
    if (a.verified != b.verified) return a.verified;
    return a.verified && a.score > b.score;
  });
  if (top_k >= 0 && static_cast<int>(ranked.size()) > top_k) ranked.resize(top_k);
  return ranked;
}

}  // namespace doac
