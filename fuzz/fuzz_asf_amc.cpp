// Any bytes, split at the first "\n@@\n" into an ASF and an AMC: both readers and the conversion
// return values or errors, never crash or hang.
#include <cstdint>
#include <cstdlib>

#include "segue/io/asf_amc.h"
#include "segue/io/motion.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const auto cut = all.find("\n@@\n");
  const std::string_view asf_text = all.substr(0, cut);
  auto asf = segue::parse_asf(asf_text, "fuzz.asf");
  if (!asf) {
    if (asf.error().message.empty()) std::abort();
    return 0;
  }
  if (cut == std::string_view::npos) {
    (void)segue::motion_from_asf_amc(*asf, nullptr);
    return 0;
  }
  auto amc = segue::parse_amc(all.substr(cut + 4), "fuzz.amc", *asf);
  if (!amc) {
    if (amc.error().line <= 0) std::abort();
    return 0;
  }
  if (amc->values.size() > (1u << 20)) return 0;
  (void)segue::motion_from_asf_amc(*asf, &*amc);
  return 0;
}
