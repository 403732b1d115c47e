#include "segue/database/plots.h"

#include "segue/math/vec3.h"

namespace segue {

std::vector<int> transitions_per_frame(const MotionDatabase& db, int clip, double min_p, bool other_only) {
  const auto uc = static_cast<std::size_t>(clip);
  SEGUE_ASSERT(clip >= 0 && uc < db.clips.size(), "transitions_per_frame: no such clip");
  const int first = db.info.clip_first_row[uc], n = db.info.clip_frames[uc];
  std::vector<int> out(static_cast<std::size_t>(n), 0);
  const auto lo = std::lower_bound(db.transitions.begin(), db.transitions.end(), first, [](const Transition& t, int row) { return t.from < row; });
  for (auto it = lo; it != db.transitions.end() && it->from < first + n; ++it) {
    if (static_cast<double>(it->probability) < min_p) continue;
    if (other_only && db.clip_of(it->to) == clip) continue;
    ++out[it->from - first];
  }
  return out;
}

std::vector<Jump> jumps_between(const MotionDatabase& db, int a, int b, double min_p) {
  SEGUE_ASSERT(a >= 0 && b >= 0 && static_cast<std::size_t>(a) < db.clips.size() && static_cast<std::size_t>(b) < db.clips.size(),
               "jumps_between: no such clip");
  const int fa = db.info.clip_first_row[a], na = db.info.clip_frames[a];
  const int fb = db.info.clip_first_row[b], nb = db.info.clip_frames[b];
  std::vector<Jump> out;
  const auto lo = std::lower_bound(db.transitions.begin(), db.transitions.end(), fa, [](const Transition& t, int row) { return t.from < row; });
  for (auto it = lo; it != db.transitions.end() && it->from < fa + na; ++it)
    if (it->to >= fb && it->to < fb + nb && static_cast<double>(it->probability) >= min_p)
      out.push_back({it->from - fa, it->to - fb, static_cast<double>(it->probability)});
  return out;
}

std::array<std::vector<double>, 3> joint_curves(const Clip& clip, int joint, EulerOrder order) {
  SEGUE_ASSERT(joint >= 0 && joint < clip.num_joints(), "joint_curves: no such joint");
  std::array<std::vector<double>, 3> out;
  std::array<double, 3> prev{0, 0, 0};
  for (int f = 0; f < clip.num_frames(); ++f) {
    prev = euler_from_quat(order, clip.rotation(f, joint), prev);
    for (int k = 0; k < 3; ++k) out[k].push_back(prev[k] * 180.0 / kPi);
  }
  return out;
}

}  // namespace segue
