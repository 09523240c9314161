#include "spinshear/schema/nearest_name.hpp"

#include <algorithm>

namespace spinshear::schema {

std::size_t levenshtein(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::size_t d = levenshtein(name, c);
    if (best.empty() || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  const std::size_t tolerated = name.size() <= 3 ? 1 : name.size() <= 8 ? 2 : 3;
  if (!best.empty() && best_distance <= tolerated) return best;
  // "warmup" for "warmup_strain" and "boxsize" for "box": a name that is the start of another
  // is a typo too.
  for (const auto& c : candidates)
    if (c.size() > name.size() && c.compare(0, name.size(), name) == 0 && name.size() >= 2)
      return c;
  std::string longest;
  for (const auto& c : candidates)
    if (c.size() >= 2 && c.size() < name.size() && name.compare(0, c.size(), c) == 0 &&
        c.size() > longest.size())
      longest = c;
  return longest;
}

}  // namespace spinshear::schema
