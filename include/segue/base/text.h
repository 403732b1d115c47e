#pragma once
// ASCII case folding for keywords, joint names and file extensions. Never locale-dependent: a
// file reads the same on every machine. Bytes outside A-Z are left as they are (UTF-8 names too).
#include <string>
#include <string_view>

namespace segue {

constexpr char ascii_lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

// Equal ignoring the case of ASCII letters.
constexpr bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  return true;
}

inline std::string ascii_lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = ascii_lower(c);
  return out;
}

// The extension of the last component of `path`, with its dot, in lower case (".bvh"); "" when
// there is none. A leading dot is a name, not an extension (".hidden"), as std::filesystem has it.
inline std::string lower_extension(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.find_last_of('.');
  if (dot == std::string_view::npos || dot == 0 || name == "..") return {};
  return ascii_lowercase(name.substr(dot));
}

}  // namespace segue
