#include "segue/retarget/mirror.h"

#include <cmath>
#include <map>

#include "segue/retarget/names.h"

namespace segue {

Result<MirrorMap> mirror_map(const Skeleton& s) {
  const int n = s.num_joints();
  MirrorMap m;
  m.partner.resize(n);
  std::map<std::string, int> left, right;
  std::vector<NormalizedName> names;
  for (int j = 0; j < n; ++j) {
    names.push_back(normalize_joint_name(s.name(j)));
    m.partner[j] = j;
    const NormalizedName& nn = names.back();
    if (nn.side == Side::Left) left[nn.base] = j;
    if (nn.side == Side::Right) right[nn.base] = j;
  }
  const std::vector<Vec3> rest = rest_positions(s);
  Vec3 lateral{};
  for (const auto& [base, l] : left) {
    const auto it = right.find(base);
    if (it == right.end()) return Error("mirroring: joint '" + s.name(l) + "' (left) has no right partner");
    m.partner[l] = it->second;
    m.partner[it->second] = l;
    lateral = lateral + (rest[l] - rest[it->second]);
    ++m.pairs;
  }
  for (const auto& [base, r] : right)
    if (!left.count(base)) return Error("mirroring: joint '" + s.name(r) + "' (right) has no left partner");
  if (m.pairs == 0) return Error("mirroring: the skeleton has no left/right joint pairs (names like LeftUpLeg and RightUpLeg)");
  const double c[3] = {std::fabs(lateral.x), std::fabs(lateral.y), std::fabs(lateral.z)};
  const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  m.axis = c[0] >= c[1] && c[0] >= c[2] ? 0 : c[1] >= c[2] ? 1 : 2;
  if (!(len > 0) || c[m.axis] < 0.95 * len)
    return Error("mirroring: the rest pose's left-right direction is not along a world axis (the left joints lie off any axis from the right ones)");
  return m;
}

Clip mirror_clip(const Clip& clip, const MirrorMap& m) {
  const int n = clip.num_frames(), J = clip.num_joints();
  SEGUE_ASSERT(static_cast<int>(m.partner.size()) == J, "mirror_clip: the map is of another skeleton");
  Clip out(J, n, clip.frame_time());
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < J; ++j) {
      Quat q = clip.rotation(f, j);
      Vec3 t = clip.translation(f, j);
      // M q M: the vector part reflected and negated (a reflection maps an axial vector v to -M v).
      if (m.axis == 0)
        q = {q.w, q.x, -q.y, -q.z}, t.x = -t.x;
      else if (m.axis == 1)
        q = {q.w, -q.x, q.y, -q.z}, t.y = -t.y;
      else
        q = {q.w, -q.x, -q.y, q.z}, t.z = -t.z;
      const int p = m.partner[j];
      out.rotation(f, p) = q;
      out.translation(f, p) = t;
    }
  return out;
}

}  // namespace segue
