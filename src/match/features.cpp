#include "segue/match/features.h"

#include <algorithm>
#include <cmath>

#include "segue/base/assert.h"
#include "segue/clip/fk.h"
#include "segue/clip/heading.h"

namespace segue {

CharacterFrame CharacterFrame::of(const Clip& clip, int frame) {
  const Vec3 p = clip.translation(frame, 0);
  return {heading_of(clip.rotation(frame, 0)), p.x, p.z};
}

void CharacterFrame::to_local(double wx, double wz, double& lx, double& lz) const {
  const double c = std::cos(yaw), s = std::sin(yaw), dx = wx - x, dz = wz - z;
  lx = c * dx - s * dz;
  lz = s * dx + c * dz;
}

void clip_match_features(const Skeleton& sk, const Clip& clip, const MatchSchema& schema, std::span<const int> joints, std::vector<float>& out) {
  SEGUE_ASSERT(joints.size() == schema.channels.size(), "clip_match_features: schema_joints of this schema");
  const int n = clip.num_frames(), J = sk.num_joints();
  if (n == 0) return;
  const double dt = clip.frame_time();
  // World positions of every joint a channel names, per frame: one FK pass per frame.
  std::vector<int> used;
  for (const int j : joints)
    if (j >= 0 && std::find(used.begin(), used.end(), j) == used.end()) used.push_back(j);
  std::vector<Vec3> world(static_cast<std::size_t>(n) * used.size());
  std::vector<Quat> wr(static_cast<std::size_t>(J));
  std::vector<Vec3> wp(static_cast<std::size_t>(J));
  if (!used.empty())
    for (int f = 0; f < n; ++f) {
      fk_frame(sk, clip.rotations(f), clip.translations(f), wr, wp);
      for (std::size_t u = 0; u < used.size(); ++u) world[static_cast<std::size_t>(f) * used.size() + u] = wp[used[u]];
    }
  const auto at = [&](int f, int joint) {
    const std::size_t u = static_cast<std::size_t>(std::find(used.begin(), used.end(), joint) - used.begin());
    return world[static_cast<std::size_t>(f) * used.size() + u];
  };
  std::vector<CharacterFrame> ground(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f) ground[f] = CharacterFrame::of(clip, f);
  // The ground k frames from f, beyond the clip's ends going on straight with the end's last step.
  const auto ground_at = [&](int g) {
    if (g >= 0 && g < n) return ground[g];
    const bool after = g >= n;
    const int e = after ? n - 1 : 0, e2 = n > 1 ? (after ? n - 2 : 1) : e;
    CharacterFrame r = ground[e];
    const double k = after ? g - e : e - g;
    r.x += k * (ground[e].x - ground[e2].x);
    r.z += k * (ground[e].z - ground[e2].z);
    return r;
  };
  const std::size_t V = static_cast<std::size_t>(schema.values()), base = out.size();
  out.resize(base + static_cast<std::size_t>(n) * V);
  for (int f = 0; f < n; ++f) {
    const CharacterFrame& me = ground[f];
    const double c = std::cos(me.yaw), s = std::sin(me.yaw);
    float* o = out.data() + base + static_cast<std::size_t>(f) * V;
    for (std::size_t ch = 0; ch < schema.channels.size(); ++ch) {
      const MatchChannel& m = schema.channels[ch];
      switch (m.kind) {
        case ChannelKind::Position: {
          const Vec3 p = at(f, joints[ch]);
          double lx, lz;
          me.to_local(p.x, p.z, lx, lz);
          *o++ = static_cast<float>(lx);
          *o++ = static_cast<float>(p.y);
          *o++ = static_cast<float>(lz);
          break;
        }
        case ChannelKind::Velocity: {
          const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
          const Vec3 v = b > a ? (at(b, joints[ch]) - at(a, joints[ch])) * (1.0 / ((b - a) * dt)) : Vec3{};
          *o++ = static_cast<float>(c * v.x - s * v.z);
          *o++ = static_cast<float>(v.y);
          *o++ = static_cast<float>(s * v.x + c * v.z);
          break;
        }
        case ChannelKind::TrajectoryPosition:
        case ChannelKind::TrajectoryDirection:
          for (const double t : m.times) {
            const CharacterFrame g = ground_at(f + static_cast<int>(std::lround(t / dt)));
            if (m.kind == ChannelKind::TrajectoryPosition) {
              double lx, lz;
              me.to_local(g.x, g.z, lx, lz);
              *o++ = static_cast<float>(lx);
              *o++ = static_cast<float>(lz);
            } else {
              *o++ = static_cast<float>(std::sin(g.yaw - me.yaw));
              *o++ = static_cast<float>(std::cos(g.yaw - me.yaw));
            }
          }
          break;
      }
    }
  }
}

FeatureNormalization FeatureNormalization::of(const MatchSchema& schema, std::span<const float> raw, int rows) {
  const std::size_t V = static_cast<std::size_t>(schema.values());
  SEGUE_ASSERT(raw.size() == V * static_cast<std::size_t>(rows), "FeatureNormalization: rows x values floats");
  FeatureNormalization n;
  n.offset.assign(V, 0.0f);
  n.scale.assign(V, 0.0f);
  if (rows == 0) return n;
  std::vector<double> mean(V, 0), var(V, 0);
  for (int r = 0; r < rows; ++r)
    for (std::size_t j = 0; j < V; ++j) mean[j] += static_cast<double>(raw[static_cast<std::size_t>(r) * V + j]);
  for (auto& m : mean) m /= rows;
  for (int r = 0; r < rows; ++r)
    for (std::size_t j = 0; j < V; ++j) {
      const double d = static_cast<double>(raw[static_cast<std::size_t>(r) * V + j]) - mean[j];
      var[j] += d * d;
    }
  std::size_t j0 = 0;
  for (const auto& ch : schema.channels) {
    const std::size_t k = static_cast<std::size_t>(ch.values());
    double spread = 0;
    for (std::size_t j = j0; j < j0 + k; ++j) spread += std::sqrt(var[j] / rows);
    spread /= static_cast<double>(k);
    for (std::size_t j = j0; j < j0 + k; ++j) {
      n.offset[j] = static_cast<float>(mean[j]);
      n.scale[j] = spread > 1e-12 ? static_cast<float>(ch.weight / spread) : 0.0f;
    }
    j0 += k;
  }
  return n;
}

void FeatureNormalization::apply(std::span<const float> raw, std::span<float> normalized) const {
  const std::size_t V = offset.size();
  SEGUE_ASSERT(V > 0 && raw.size() % V == 0 && normalized.size() == raw.size(), "FeatureNormalization::apply: rows x values floats");
  for (std::size_t i = 0; i < raw.size(); ++i) normalized[i] = (raw[i] - offset[i % V]) * scale[i % V];
}

}  // namespace segue
