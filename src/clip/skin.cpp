#include "segue/clip/skin.h"

#include "segue/clip/fk.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace segue {

std::uint64_t next_mesh_id() {
  static std::atomic<std::uint64_t> n{0};
  return ++n;
}

void skin_palette(std::span<const Quat> wr, std::span<const Vec3> wp, std::span<const Vec3> rest, std::vector<float>& out, std::span<const Quat> bind) {
  out.resize(wr.size() * 12);
  for (std::size_t j = 0; j < wr.size(); ++j) {
    const Quat q = bind.empty() ? wr[j] : wr[j] * quat_conj(bind[j]);
    const Mat3 r = quat_to_mat3(q);
    const Vec3 t = wp[j] - quat_rotate(q, rest[j]);
    float* o = out.data() + j * 12;
    const double tv[3] = {t.x, t.y, t.z};
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) o[i * 4 + k] = static_cast<float>(r.m[i][k]);
      o[i * 4 + 3] = static_cast<float>(tv[i]);
    }
  }
}

std::vector<Vec3> skin_positions(const SkinnedMesh& m, std::span<const float> pal) {
  std::vector<Vec3> out(m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3 x = m.positions[v];
    Vec3 acc{};
    for (int k = 0; k < 4; ++k) {
      const int j = m.joints[v][k];
      const double w = static_cast<double>(m.weights[v][k]);
      if (j < 0 || w <= 0) continue;
      const float* f = pal.data() + static_cast<std::size_t>(j) * 12;
      double o[12];
      for (int i = 0; i < 12; ++i) o[i] = static_cast<double>(f[i]);
      acc += Vec3{o[0] * x.x + o[1] * x.y + o[2] * x.z + o[3], o[4] * x.x + o[5] * x.y + o[6] * x.z + o[7], o[8] * x.x + o[9] * x.y + o[10] * x.z + o[11]} * w;
    }
    out[v] = acc;
  }
  return out;
}

double planted_sole_height(const Skeleton& s, const Clip& clip, std::span<const SkinnedMesh> meshes, std::span<const Vec3> rest,
                           std::span<const std::uint8_t> contacts) {
  std::vector<int> planted;
  for (int f = 0; f < clip.num_frames() && f < static_cast<int>(contacts.size()); ++f)
    if (contacts[f] != 0) planted.push_back(f);
  if (planted.empty() || meshes.empty() || clip.num_joints() != s.num_joints()) return 0;
  const int n = std::min<int>(24, static_cast<int>(planted.size()));
  std::vector<Quat> wr(s.num_joints());
  std::vector<Vec3> wp(s.num_joints());
  std::vector<float> palette;
  std::vector<double> lows;
  for (int k = 0; k < n; ++k) {
    const int f = planted[static_cast<std::size_t>(k) * planted.size() / static_cast<std::size_t>(n)];
    fk_frame(s, clip.rotations(f), clip.translations(f), wr, wp);
    skin_palette(wr, wp, rest, palette);
    double low = 1e300;
    for (const SkinnedMesh& m : meshes)
      for (const Vec3& v : skin_positions(m, palette)) low = std::min(low, v.y);
    lows.push_back(low);
  }
  std::nth_element(lows.begin(), lows.begin() + static_cast<std::ptrdiff_t>(lows.size() / 2), lows.end());
  return lows[lows.size() / 2];
}

void scale_mesh(SkinnedMesh& m, double f) {
  for (Vec3& p : m.positions) p = p * f;
  m.id = next_mesh_id();
}

}  // namespace segue
