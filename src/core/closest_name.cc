#include "core/closest_name.h"

#include <algorithm>
#include <cstdlib>

namespace doac {

int EditDistance(const std::string& a, const std::string& b, int bound) {
  // Optimal string alignment distance over one flat table, row by row. A
  // row's smallest value never falls below the smaller of the two rows
  // before it (plus one for the older), so once two rows in a row are all
  // above `bound` the distance is too.
  const size_t n = a.size(), m = b.size(), w = m + 1;
  std::vector<int> d((n + 1) * w, 0);
  for (size_t i = 0; i <= n; ++i) d[i * w] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[j] = static_cast<int>(j);
  int prev_min = 0;
  for (size_t i = 1; i <= n; ++i) {
    int row_min = d[i * w];
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      int v =
          std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1, d[(i - 1) * w + j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      }
      d[i * w + j] = v;
      row_min = std::min(row_min, v);
    }
    if (row_min > bound && prev_min > bound) return bound + 1;
    prev_min = row_min;
  }
  return std::min(d[n * w + m], bound + 1);
}

std::string ClosestName(const std::string& typed, const std::vector<std::string>& candidates) {
  if (typed.empty()) return "";
  if (typed.size() >= 3) {
    std::string best;
    for (const std::string& c : candidates) {
      if (c.size() > typed.size() && c.compare(0, typed.size(), typed) == 0 &&
          (best.empty() || c.size() < best.size())) {
        best = c;
      }
    }
    if (!best.empty()) return best;
  }
  std::string best;
  int best_d = 0;
  for (const std::string& c : candidates) {
    const int limit = std::max<int>(2, static_cast<int>(c.size()) / 3);
    // The distance is at least the difference in length: a candidate that
    // cannot be close enough, or cannot beat the best so far, is skipped
    // (a long mistyped key is not compared with every name in full).
    const int apart = std::abs(static_cast<int>(c.size()) - static_cast<int>(typed.size()));
    if (apart > limit || (!best.empty() && apart >= best_d)) continue;
    const int d = EditDistance(typed, c, best.empty() ? limit : std::min(limit, best_d - 1));
    if (d <= limit && (best.empty() || d < best_d)) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

}  // namespace doac
