#include "segue/base/error.h"

#include <cstdio>
#include <cstdlib>

namespace segue {

std::string Error::to_string() const {
  std::string s;
  if (!file.empty()) s += file + ":";
  if (line > 0) {
    s += std::to_string(line) + ":";
    if (column > 0) s += std::to_string(column) + ":";
  }
  if (!s.empty()) s += " ";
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
