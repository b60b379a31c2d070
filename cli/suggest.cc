#include "suggest.h"

#include <algorithm>
#include <cctype>

#include "message.h"

namespace stickslip::cli {

int EditDistance(const std::string& a, const std::string& b) {
  // One row of the dynamic-programming table at a time.
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      const int substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitute});
      diagonal = above;
    }
  }
  return row[b.size()];
}

namespace {
std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}
}  // namespace

std::string ClosestMatch(const std::string& word,
                         const std::vector<std::string>& candidates) {
  const std::string w = Lower(word);
  const int limit = std::max<int>(1, (static_cast<int>(w.size()) + 2) / 3);
  std::string best;
  int best_distance = limit + 1;
  for (const std::string& candidate : candidates) {
    // Within `limit` edits only if |word| <= 1.5 |candidate| + 1 (or a
    // prefix of it): skip the quadratic distance of a hopeless pair.
    if (w.size() > candidate.size() + candidate.size() / 2 + 3) continue;
    const std::string c = Lower(candidate);
    int distance = EditDistance(w, c);
    // A key typed as a prefix ("sample" for "sample_interval") is a
    // plausible slip even when far in edit distance.
    if (distance > limit && w.size() >= 3 && c.compare(0, w.size(), w) == 0) {
      distance = limit;
    }
    // Replacing every character is no typo: "t" is not a misspelt "v".
    if (distance >= static_cast<int>(std::max(w.size(), c.size()))) continue;
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

std::string QuotedList(const std::vector<std::string>& items) {
  constexpr size_t kShown = 24;
  std::string out;
  for (size_t i = 0; i < items.size() && i < kShown; ++i) {
    if (i > 0) out += ", ";
    out += Quoted(items[i], 30);
  }
  if (items.size() > kShown) out += ", … (" + std::to_string(items.size() - kShown) + " more)";
  return out;
}

std::string SuggestionSuffix(const std::string& word,
                             const std::vector<std::string>& candidates) {
  const std::string match = ClosestMatch(word, candidates);
  if (!match.empty()) return " (did you mean " + Quoted(match) + "?)";
  if (candidates.empty()) return "";
  return " (expected one of " + QuotedList(candidates) + ")";
}

}  // namespace stickslip::cli
