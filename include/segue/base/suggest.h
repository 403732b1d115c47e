#pragma once
// "Did you mean": the names closest to a mistyped one, for messages about flags, commands, clips
// and joints. Costs O(len(a) * len(b)) per candidate; meant for lists of a few thousand names.
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace segue {

// Levenshtein distance, ASCII case-insensitive; a transposition of two neighbours costs 1
// (optimal string alignment), so "indx" -> "index" is 1 and "thresold" -> "threshold" is 1.
int edit_distance(std::string_view a, std::string_view b);

// The candidates within a distance that scales with the name (1 up to 4 letters, then a third of
// its length), closest first, at most `max`. A candidate that starts with the name, or contains
// it (case-insensitive), also counts as close ("joint_Root" for "Root").
std::vector<std::string> closest_names(std::string_view name, std::span<const std::string> candidates, std::size_t max = 3);

// " (did you mean 'a' or 'b'?)" or "", for the end of a message; `quote` wraps each name.
std::string did_you_mean(std::string_view name, std::span<const std::string> candidates, std::string_view quote = "'");

// "a, b, c and 7 more": a list for a message, shortened after `max` names.
std::string name_list(std::span<const std::string> names, std::size_t max = 8);

// A word for a POSIX shell command a message suggests: single-quoted unless it is plain
// (letters, digits and / . _ - + : , = @).
std::string shell_quote(std::string_view word);

}  // namespace segue
