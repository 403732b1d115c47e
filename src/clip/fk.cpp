#include "segue/clip/fk.h"

#include <algorithm>

namespace segue {

void fk_frame(const Skeleton& skeleton, std::span<const Quat> local_rotations, std::span<const Vec3> local_translations, std::span<Quat> out_world_rotations,
              std::span<Vec3> out_world_positions) {
  const int n = skeleton.num_joints();
  SEGUE_ASSERT(static_cast<int>(local_rotations.size()) >= n && static_cast<int>(local_translations.size()) >= n, "fk_frame: inputs smaller than the skeleton");
  SEGUE_ASSERT(static_cast<int>(out_world_rotations.size()) >= n && static_cast<int>(out_world_positions.size()) >= n,
               "fk_frame: outputs smaller than the skeleton");
  const auto parents = skeleton.parents();
  for (int j = 0; j < n; ++j) {
    const int p = parents[j];
    const auto uj = static_cast<std::size_t>(j);
    if (p < 0) {
      out_world_rotations[uj] = local_rotations[uj];
      out_world_positions[uj] = local_translations[uj];
    } else {
      const auto up = static_cast<std::size_t>(p);
      out_world_rotations[uj] = out_world_rotations[up] * local_rotations[uj];
      out_world_positions[uj] = out_world_positions[up] + quat_rotate(out_world_rotations[up], local_translations[uj]);
    }
  }
}

void fk_end_sites(const Skeleton& skeleton, std::span<const Quat> world_rotations, std::span<const Vec3> world_positions,
                  std::span<Vec3> out_end_site_positions) {
  const auto sites = skeleton.end_sites();
  SEGUE_ASSERT(out_end_site_positions.size() >= sites.size(), "fk_end_sites: output too small");
  for (std::size_t e = 0; e < sites.size(); ++e) {
    const auto p = static_cast<std::size_t>(sites[e].parent);
    out_end_site_positions[e] = world_positions[p] + quat_rotate(world_rotations[p], sites[e].offset);
  }
}

std::vector<Vec3> fk_positions(const Skeleton& skeleton, const Clip& clip, int frame) {
  std::vector<Quat> wr(static_cast<std::size_t>(skeleton.num_joints()));
  std::vector<Vec3> wp(wr.size());
  fk_frame(skeleton, clip.rotations(frame), clip.translations(frame), wr, wp);
  return wp;
}

Bounds motion_bounds(const Skeleton& skeleton, const Clip& clip) {
  const auto nj = static_cast<std::size_t>(skeleton.num_joints());
  std::vector<Quat> wr(nj), rest_r(nj, quat_identity());
  std::vector<Vec3> wp(nj), ep(static_cast<std::size_t>(skeleton.num_end_sites()));
  std::vector<Vec3> rest_t(skeleton.offsets().begin(), skeleton.offsets().end());
  Bounds b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  auto grow = [&b](Vec3 p) {
    for (int k = 0; k < 3; ++k) {
      b.min[k] = std::min(b.min[k], p[k]);
      b.max[k] = std::max(b.max[k], p[k]);
    }
  };
  const int frames = std::max(clip.num_frames(), 1);
  for (int f = 0; f < frames; ++f) {
    if (clip.num_frames() > 0)
      fk_frame(skeleton, clip.rotations(f), clip.translations(f), wr, wp);
    else
      fk_frame(skeleton, rest_r, rest_t, wr, wp);
    fk_end_sites(skeleton, wr, wp, ep);
    for (const Vec3& p : wp) grow(p);
    for (const Vec3& p : ep) grow(p);
  }
  return b;
}

}  // namespace segue
