#include "segue/clip/contacts.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "segue/clip/fk.h"

namespace segue {

double leg_length(const Skeleton& s, int foot) {
  if (foot < 0 || foot >= s.num_joints()) return 0;
  const int shin = s.parent(foot);
  if (shin < 0) return 0;
  return length(s.offset(foot)) + length(s.offset(shin));
}

ContactThresholds contact_thresholds(double leg) { return {0.05 * leg, 0.5 * leg}; }

std::vector<std::uint8_t> foot_contacts(const Skeleton& s, const Clip& c, int lf, int rf, ContactThresholds t) {
  const double height = t.height, speed = t.speed;
  const int n = c.num_frames();
  std::vector<std::array<Vec3, 2>> p(static_cast<std::size_t>(n));
  double ground = 1e300;
  for (int f = 0; f < n; ++f) {
    const auto wp = fk_positions(s, c, f);
    p[f] = {wp[lf], wp[rf]};
    ground = std::min({ground, wp[lf].y, wp[rf].y});
  }
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(n), 0), out(static_cast<std::size_t>(n), 0);
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    for (int k = 0; k < 2; ++k) {
      const Vec3 d = p[b][k] - p[a][k];
      const double v = b > a ? length(Vec3{d.x, 0, d.z}) / ((b - a) * c.frame_time()) : 0.0;
      if (p[f][k].y - ground < height && v < speed) raw[f] |= static_cast<std::uint8_t>(1u << k);
    }
  }
  // Median of 5 per foot bit.
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 2; ++k) {
      int on = 0, total = 0;
      for (int d = -2; d <= 2; ++d) {
        const int g = std::clamp(f + d, 0, n - 1);
        on += (raw[g] >> k) & 1;
        ++total;
      }
      if (2 * on > total) out[f] |= static_cast<std::uint8_t>(1u << k);
    }
  return out;
}

std::vector<std::uint8_t> foot_contacts(const Skeleton& s, const Clip& c, int lf, int rf) {
  const double leg = leg_length(s, lf);
  if (lf < 0 || rf < 0 || leg <= 0) return std::vector<std::uint8_t>(static_cast<std::size_t>(c.num_frames()), 0);
  return foot_contacts(s, c, lf, rf, contact_thresholds(leg));
}

}  // namespace segue
