#include "segue/base/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace segue {

namespace {
// The first number in a file ("max" or an unreadable file: none).
double number_in(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return 0;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  return end != word.c_str() && v > 0 && std::isfinite(v) ? v : 0;
}
}  // namespace

double memory_budget_bytes() {
  if (const char* e = std::getenv("SEGUE_MEMORY_LIMIT")) {
    char* end = nullptr;
    const double gb = std::strtod(e, &end);
    if (end != e && gb > 0 && std::isfinite(gb)) return gb * 1e9;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  double least = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 8e9 / 0.75;
  if (rlimit r{}; ::getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY) least = std::min(least, static_cast<double>(r.rlim_cur));
  // The process's own cgroup (v2: one line "0::/path"); v1's memory controller at its usual place.
  {
    std::ifstream cg("/proc/self/cgroup");
    for (std::string line; std::getline(cg, line);) {
      if (line.rfind("0::", 0) != 0) continue;
      const std::string file = "/sys/fs/cgroup" + line.substr(3) + "/memory.max";
      if (const double v = number_in(file.c_str()); v > 0) least = std::min(least, v);
    }
  }
  if (const double v = number_in("/sys/fs/cgroup/memory.max"); v > 0) least = std::min(least, v);
  if (const double v = number_in("/sys/fs/cgroup/memory/memory.limit_in_bytes"); v > 0 && v < 1e18) least = std::min(least, v);
  return 0.75 * least;
}

std::string memory_problem(double bytes, const std::string& what) {
  const double limit = memory_budget_bytes();
  if (bytes <= limit) return "";
  const auto size = [](double v) {
    char t[32];
    if (v >= 1e9)
      std::snprintf(t, sizeof t, "%.1f GB", v / 1e9);
    else
      std::snprintf(t, sizeof t, "%.0f MB", v / 1e6);
    return std::string(t);
  };
  return what + " would need about " + size(bytes) + ", more than the " + size(limit) +
      " this machine allows (three quarters of its memory, address-space and control-group limits; SEGUE_MEMORY_LIMIT=GB sets it)";
}

}  // namespace segue
