#include "daemon/config/config_keys.h"

#include <algorithm>
#include <cctype>

namespace changemon::config_detail {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Optimal string alignment distance (Levenshtein plus adjacent transposition).
size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string parentOf(const std::string& path) {
  auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

std::string leafOf(const std::string& path) {
  auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

}  // namespace

std::string closestKey(const std::string& unknown, const std::vector<std::string>& known) {
  const std::string leaf = lower(leafOf(unknown));
  const std::string parent = parentOf(unknown);
  // Long names tolerate more typos; a one-letter key matches nothing by accident.
  const size_t limit = std::max<size_t>(1, std::min<size_t>(3, leaf.size() / 3));
  std::string best;
  size_t best_distance = limit + 1;
  bool best_same_parent = false;
  for (const auto& candidate : known) {
    // Guard the quadratic distance against absurdly long keys (fuzzed input).
    if (leaf.size() > 4 * candidate.size() + 8) continue;
    size_t distance = editDistance(leaf, lower(leafOf(candidate)));
    bool same_parent = parentOf(candidate) == parent;
    if (distance < best_distance ||
        (distance == best_distance && same_parent && !best_same_parent)) {
      best = candidate;
      best_distance = distance;
      best_same_parent = same_parent;
    }
  }
  return best;
}

}  // namespace changemon::config_detail
