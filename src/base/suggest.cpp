#include "segue/base/suggest.h"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace segue {
namespace {
char lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }
std::string lowered(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}
// Every letter of `a` in `b`, in order, and the same first letter (a word typed with letters left out).
// Leading dashes (of flags) are left out of the comparison.
bool is_subsequence(std::string_view a, std::string_view b) {
  while (!a.empty() && a.front() == '-') a.remove_prefix(1);
  while (!b.empty() && b.front() == '-') b.remove_prefix(1);
  if (a.size() < 4 || b.empty() || a[0] != b[0]) return false;
  std::size_t j = 0;
  for (char c : b)
    if (j < a.size() && c == a[j]) ++j;
  return j == a.size();
}
}  // namespace

int edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  // Three rows: two back for the transposition.
  std::vector<int> prev2(m + 1), prev(m + 1), cur(m + 1);
  std::iota(prev.begin(), prev.end(), 0);
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, cur);
  }
  return prev[m];
}

std::vector<std::string> closest_names(std::string_view name, std::span<const std::string> candidates, std::size_t max) {
  const int limit = name.size() <= 4 ? 1 : static_cast<int>(name.size() / 3);
  const std::string low = lowered(name);
  std::vector<std::pair<int, const std::string*>> scored;
  for (const std::string& c : candidates) {
    if (c.empty()) continue;
    int d = edit_distance(name, c);
    const std::string lc = lowered(c);
    if (d > limit && low.size() >= 3 && lc.find(low) != std::string::npos) d = limit;  // a part of the name
    if (d > limit && is_subsequence(low, lc)) d = limit;                               // letters left out ("tresh" for "threshold")
    if (d <= limit && d < static_cast<int>(std::max(name.size(), c.size()))) scored.emplace_back(d, &c);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& [d, c] : scored) {
    if (out.size() >= max) break;
    if (std::find(out.begin(), out.end(), *c) == out.end()) out.push_back(*c);
  }
  return out;
}

std::string did_you_mean(std::string_view name, std::span<const std::string> candidates, std::string_view quote) {
  const auto close = closest_names(name, candidates);
  if (close.empty()) return "";
  std::string out = " (did you mean ";
  for (std::size_t k = 0; k < close.size(); ++k) {
    if (k) out += k + 1 == close.size() ? " or " : ", ";
    out += std::string(quote) + close[k] + std::string(quote);
  }
  return out + "?)";
}

std::string name_list(std::span<const std::string> names, std::size_t max) {
  std::string out;
  for (std::size_t k = 0; k < names.size() && k < max; ++k) out += (k ? ", " : "") + names[k];
  if (names.size() > max) out += " and " + std::to_string(names.size() - max) + " more";
  return out;
}

std::string shell_quote(std::string_view word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || std::string_view("/._-+:,=@").find(c) != std::string_view::npos;
  });
  if (plain) return std::string(word);
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace segue
