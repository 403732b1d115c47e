// Any bytes as one of the small files a user gives segue: the first byte picks the reader (plan,
// path, steering script, build configuration), the rest is the file. Each gives a value within
// its documented bounds or an error naming the file, never a crash or a hang.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "segue/database/options.h"
#include "segue/synth/inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto refused = [](const segue::Error& e) {
    if (e.message.empty() || e.file.empty()) std::abort();  // every refusal says what and where
  };
  switch (data[0] % 4) {
    case 0: {
      auto p = segue::parse_plan(text, "plan.json");
      if (!p) return refused(p.error()), 0;
      if (p->empty() || p->size() > segue::kMaxInputItems) std::abort();
      for (const auto& s : *p)
        if (s.from_frame < 0 || s.to_frame < 0 || s.from_clip.empty() || s.to_clip.empty()) std::abort();
      break;
    }
    case 1: {
      auto p = segue::parse_path(text, "path.json");
      if (!p) return refused(p.error()), 0;
      if (p->size() < 2 || p->size() > segue::kMaxInputItems) std::abort();
      for (const auto& q : *p)
        if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || std::abs(q[0]) > 1e5 || std::abs(q[1]) > 1e5) std::abort();
      break;
    }
    case 2: {
      auto p = segue::parse_steer_script(text, "steer.txt");
      if (!p) return refused(p.error()), 0;
      double last = 0;
      for (const auto& c : *p) {
        if (!std::isfinite(c.time) || !std::isfinite(c.yaw) || !(c.speed >= 0 && c.speed <= 20) || c.time < last) std::abort();
        last = c.time;
      }
      break;
    }
    default: {
      segue::DatabaseOptions o;
      o.retarget = false;  // named joint weights need the definition files, not the point here
      if (auto s = segue::options_from_text(text, o, "config.json"); !s) return refused(s.error()), 0;
      if (auto v = o.validate(); !v && v.error().message.empty()) std::abort();
      break;
    }
  }
  return 0;
}
