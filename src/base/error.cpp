#include "segue/base/error.h"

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
  return s;
}

namespace detail {
void assert_fail(const char* expr, const char* msg, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: assertion failed: %s (%s)\n", file, line, expr, msg);
  std::abort();
}
}  // namespace detail

}  // namespace segue
