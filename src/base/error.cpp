#include "segue/base/error.h"

#include "segue/base/text.h"

#include <cstdio>
#include <cstdlib>

namespace segue {

std::string Error::to_string() const {
  // "file: line 12, column 5: message": the words make the position plain to read and to grep.
  std::string s = file;
  if (line > 0) {
    s += (s.empty() ? "line " : ": line ") + std::to_string(line);
    if (column > 0) s += ", column " + std::to_string(column);
  }
  if (!s.empty()) s += ": ";
  s += message;
  return printable(s);  // a crafted file or clip name cannot send the terminal escape sequences
}

Error error_at_offset(std::string message, std::string file, std::string_view text, std::size_t offset) {
  int line = 1, column = 1;
  for (std::size_t k = 0; k < offset && k < text.size(); ++k) {
    if (text[k] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return Error(std::move(message), std::move(file), line, column);
}

namespace detail {
void assert_fail(const char* expr, const char* msg, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: assertion failed: %s (%s)\n", file, line, expr, msg);
  std::abort();
}
}  // namespace detail

}  // namespace segue
