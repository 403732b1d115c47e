#include "segue/clip/clip.h"

namespace segue {

Clip::Clip(int num_joints, int num_frames, double frame_time) : num_joints_(num_joints), num_frames_(num_frames), frame_time_(frame_time) {
  SEGUE_ASSERT(num_joints >= 0 && num_frames >= 0, "negative clip size");
  const std::size_t n = static_cast<std::size_t>(num_joints) * static_cast<std::size_t>(num_frames);
  rot_.assign(n, quat_identity());
  pos_.assign(n, Vec3{});
}

}  // namespace segue
