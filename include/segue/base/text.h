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

// `text` safe to show on a terminal: control characters other than newline and tab (ESC, CR,
// backspace, DEL, and the C1 controls U+0080..U+009F in UTF-8) become \xNN, so a crafted clip or
// file name cannot move the cursor, rewrite a line or send a terminal command. Other UTF-8 is
// kept. `state` carries a lead byte 0xC2 split from its continuation across calls (0: none).
inline std::string printable(std::string_view text, unsigned char* state = nullptr) {
  std::string out;
  out.reserve(text.size());
  unsigned char held = state ? *state : 0;
  const auto hex = [&out](unsigned c) {
    static const char digits[] = "0123456789abcdef";
    out += "\\x";
    out += digits[c >> 4];
    out += digits[c & 15];
  };
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (held) {
      held = 0;
      if (c >= 0x80 && c <= 0x9f) {  // U+0080..U+009F: a C1 control
        hex(c);
        continue;
      }
      out += static_cast<char>(0xc2);
    }
    if (c == 0xc2) {
      held = c;
    } else if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      hex(c);
    } else {
      out += ch;
    }
  }
  if (state)
    *state = held;
  else if (held)
    out += static_cast<char>(0xc2);
  return out;
}

}  // namespace segue
