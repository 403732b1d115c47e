// Any bytes: the BVH reader returns a document or an error with a line, never crashes or hangs.
// An accepted document must survive conversion and a bit-exact write/read round trip.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "segue/io/bvh.h"
#include "segue/io/motion.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  segue::BvhReadOptions opt;
  opt.threads = 1 + static_cast<int>(size % 3);
  auto doc = segue::parse_bvh(text, "fuzz.bvh", opt);
  if (!doc) {
    if (doc.error().line <= 0) std::abort();  // every refusal names a line
    return 0;
  }
  // Harness limits, not reader limits: a clip holds frames x joints poses, and a skeleton of
  // thousands of channel-less joints over many frames is valid BVH but gigabytes once converted.
  const auto frames = static_cast<std::size_t>(doc->num_frames);
  if (frames * static_cast<std::size_t>(doc->num_channels) > (1u << 20) || frames * doc->joints.size() > (1u << 20)) return 0;
  auto again = segue::parse_bvh(segue::write_bvh(*doc), "again.bvh");
  if (!again || again->values.size() != doc->values.size() ||
      (!doc->values.empty() && std::memcmp(again->values.data(), doc->values.data(), doc->values.size() * sizeof(double)) != 0))
    std::abort();
  auto m = segue::motion_from_bvh(*doc);
  if (!m) std::abort();  // documents from the reader always convert
  (void)segue::bvh_from_motion(m->skeleton, m->clip);
  return 0;
}
