#pragma once
// Number scanning and printing shared by the text readers and writers (private to io).
#include <charconv>
#include <cstdint>
#include <string>
#include <system_error>

namespace segue::detail {

// Parses a decimal floating-point number at p (optional sign, digits, optional '.', digits,
// optional exponent); on success advances p and returns true. Rejects inf/nan/hex. Exact: plain
// decimals with <= 19 significant digits and <= 22 fraction digits take Clinger's fast path
// (an exactly representable mantissa divided by an exact power of ten, one correctly rounded
// division); everything else goes to std::from_chars. Both give the correctly rounded double.
inline bool scan_double(const char*& p, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* s = p;
  bool neg = false;
  if (s < end && (*s == '-' || *s == '+')) {
    neg = *s == '-';
    ++s;
  }
  const char* digits_begin = s;
  std::uint64_t mant = 0;
  int sig = 0, frac = 0;
  bool any = false;
  // sig counts significant digits (from the first non-zero one); mant takes at most 19 of them, so
  // it never wraps (a wrapped mant of 0 once stopped the count and let a 40-digit number through
  // the fast path with a wrong value; found by fuzz_bvh).
  const auto digit = [&](unsigned d) {
    if (sig > 0 || d != 0) ++sig;
    if (sig <= 19) mant = mant * 10 + d;
    any = true;
    ++s;
  };
  while (s < end && static_cast<unsigned>(*s - '0') < 10u) digit(static_cast<unsigned>(*s - '0'));
  if (s < end && *s == '.') {
    ++s;
    while (s < end && static_cast<unsigned>(*s - '0') < 10u) {
      digit(static_cast<unsigned>(*s - '0'));
      ++frac;
    }
  }
  if (!any) return false;
  const bool has_exp = s < end && (*s == 'e' || *s == 'E');
  if (!has_exp && sig <= 19 && frac <= 22 && mant <= (std::uint64_t{1} << 53)) {
    const double v = static_cast<double>(mant) / kPow10[frac];
    out = neg ? -v : v;
    p = s;
    return true;
  }
  double v = 0;
  const auto r = std::from_chars(digits_begin, end, v, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return false;
  if (r.ec != std::errc{} || r.ptr == digits_begin) return false;
  out = neg ? -v : v;
  p = r.ptr;
  return true;
}

// Shortest text that reads back as exactly `v` ("-0" for negative zero).
inline void append_double(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace segue::detail
