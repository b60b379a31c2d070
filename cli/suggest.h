// cli/suggest.h — "did you mean ...?" for misspelt keys and names.
#ifndef STICKSLIP_CLI_SUGGEST_H_
#define STICKSLIP_CLI_SUGGEST_H_

#include <string>
#include <vector>

namespace stickslip::cli {

// Levenshtein distance (insertions, deletions, substitutions; each cost 1).
int EditDistance(const std::string& a, const std::string& b);

// The candidate closest to `word` (case-insensitive edit distance), or "" if
// none is close enough to be a plausible typo: distance <= max(1, |word| / 3)
// rounded up, or a case-insensitive prefix match of at least 3 characters;
// and never a candidate that shares no character position with the word.
std::string ClosestMatch(const std::string& word,
                         const std::vector<std::string>& candidates);

// " (did you mean \"x\"?)" or " (expected one of \"a\", \"b\", ...)"; the
// list is used when no candidate is close. Names are quoted by Quoted()
// (message.h): candidates may come from a file (a CSV header).
std::string SuggestionSuffix(const std::string& word,
                             const std::vector<std::string>& candidates);

// "\"a\", \"b\", \"c\"": each item as Quoted(item, 30), at most 24 of
// them, then ", … (N more)".
std::string QuotedList(const std::vector<std::string>& items);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_SUGGEST_H_
