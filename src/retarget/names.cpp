#include "segue/retarget/names.h"

#include <cctype>
#include <vector>

namespace segue {

std::string_view side_name(Side s) {
  switch (s) {
    case Side::Left:
      return "left";
    case Side::Right:
      return "right";
    case Side::Center:
      break;
  }
  return "center";
}

namespace {
char lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }
bool alnum(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }
bool upper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool lowerc(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }

bool starts_with_ci(std::string_view s, std::string_view p) {
  if (s.size() < p.size()) return false;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (lower(s[i]) != lower(p[i])) return false;
  return true;
}

// Words split at separators and case changes: "LHipJoint" -> L Hip Joint, "UpperArm_L" -> Upper Arm L,
// "Spine01" -> Spine 01 (digits stay attached to the previous word when they end it).
std::vector<std::string> words(std::string_view s) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (!alnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const char p = s[i - 1];
      const bool case_up = upper(c) && lowerc(p);                                             // aB
      const bool acronym_end = upper(c) && upper(p) && i + 1 < s.size() && lowerc(s[i + 1]);  // ABc -> A Bc
      if (case_up || acronym_end) flush();
    }
    cur += c;
  }
  flush();
  return out;
}
}  // namespace

NormalizedName normalize_joint_name(std::string_view name, const std::function<bool(std::string_view)>& known_base) {
  if (const auto colon = name.rfind(':'); colon != std::string_view::npos) name = name.substr(colon + 1);
  NormalizedName n;
  for (char c : name)
    if (alnum(c)) n.full += lower(c);
  static constexpr std::string_view prefixes[] = {"cc_base_", "rl_", "org_", "def_", "mch_", "bn_", "bip01_", "bip01 ", "bip01", "mixamorig"};
  for (bool again = true; again;) {
    again = false;
    for (auto p : prefixes) {
      if (starts_with_ci(name, p) && name.size() > p.size()) {
        name.remove_prefix(p.size());
        again = true;
      }
    }
  }
  std::vector<std::string> w = words(name);
  for (std::size_t i = 0; i < w.size() && n.side == Side::Center; ++i) {
    std::string lw;
    for (char c : w[i]) lw += lower(c);
    if (lw == "left" || lw == "l")
      n.side = Side::Left;
    else if (lw == "right" || lw == "r")
      n.side = Side::Right;
    else
      continue;
    if (w.size() > 1)
      w.erase(w.begin() + static_cast<std::ptrdiff_t>(i));
    else
      n.side = Side::Center;  // a joint called just "L"
  }
  for (const auto& x : w)
    for (char c : x) n.base += lower(c);
  if (n.side == Side::Center && w.size() == 1 && n.base.size() > 3 && (n.base[0] == 'l' || n.base[0] == 'r') && known_base &&
      known_base(std::string_view(n.base).substr(1)) && !known_base(n.base)) {
    n.side = n.base[0] == 'l' ? Side::Left : Side::Right;
    n.base.erase(0, 1);
  }
  return n;
}

}  // namespace segue
