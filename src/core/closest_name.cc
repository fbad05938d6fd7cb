#include "core/closest_name.h"

#include <algorithm>

namespace doac {

int EditDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment distance, full table (names are short).
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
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
    const int d = EditDistance(typed, c);
    const int limit = std::max<int>(2, static_cast<int>(c.size()) / 3);
    if (d <= limit && (best.empty() || d < best_d)) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

}  // namespace doac
