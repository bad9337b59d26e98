#pragma once
// "Did you mean": the valid names closest to a mistyped one (options, commands, law names), by edit
// distance (optimal string alignment: insertions, deletions, substitutions and swaps of two neighbours
// cost 1), ignoring case and leading dashes, so `--gama`, `--Gamma`, `-gamma` all find `--gamma`.
#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace microbed {

inline std::string fold_name(std::string_view s) {
  while (!s.empty() && s.front() == '-') s.remove_prefix(1);
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Optimal-string-alignment distance between a and b (as given: fold them first to ignore case).
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// The candidates nearest to `s` (all those at the smallest distance, in the candidates' order), if that
// distance is small for the name's length: at most 1 for up to 5 characters, 2 up to 8, 3 beyond (so a
// two-letter typo is not matched to any two-letter name). A name that is the start of a candidate (3
// characters or more) matches it too.
inline std::vector<std::string> closest_names(std::string_view s,
                                              const std::vector<std::string>& candidates) {
  const std::string f = fold_name(s);
  const std::size_t limit = f.size() <= 5 ? 1 : f.size() <= 8 ? 2 : 3;
  std::size_t best = limit + 1;
  std::vector<std::string> out;
  for (const std::string& c : candidates) {
    const std::string fc = fold_name(c);
    std::size_t dist = edit_distance(f, fc);
    if (dist > limit && f.size() >= 3 && fc.compare(0, f.size(), f) == 0) dist = limit;
    if (dist < best) {
      best = dist;
      out.clear();
    }
    if (dist == best && dist <= limit && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

// " (did you mean X?)", " (did you mean X or Y?)", or "" when nothing is close.
inline std::string did_you_mean(std::string_view s, const std::vector<std::string>& candidates) {
  const std::vector<std::string> near = closest_names(s, candidates);
  if (near.empty()) return {};
  std::string t = " (did you mean ";
  for (std::size_t i = 0; i < near.size() && i < 3; ++i)
    t += (i == 0 ? "" : i + 1 == std::min<std::size_t>(near.size(), 3) ? " or " : ", ") + near[i];
  return t + "?)";
}

}  // namespace microbed
