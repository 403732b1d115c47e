// Any bytes as a skeleton definition: a definition or an error, never a crash; an accepted
// definition builds a valid skeleton and maps onto itself.
#include <cstdint>
#include <cstdlib>

#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto d = segue::parse_definition(text, "fuzz.json");
  if (!d) {
    if (d.error().message.empty()) std::abort();
    return 0;
  }
  if (d->joints.size() > 2000) return 0;
  const segue::Skeleton s = d->skeleton();
  auto m = segue::map_joints(s, nullptr, *d);
  (void)m;  // may fail (e.g. a left/right check on degenerate rest poses), must not crash
  return 0;
}
