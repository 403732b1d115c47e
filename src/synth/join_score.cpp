#include "segue/synth/join_score.h"

#include <algorithm>

#include "segue/base/assert.h"

namespace segue {

namespace {
// The frames a join at output frame k disturbs: the angular velocity across the cut (k-1 -> k)
// enters the accelerations at k-1 and k. The score takes the larger of the two, and the capture's
// scale is the same statistic (the larger of two consecutive frames' values) over the source
// clips, so a flawless join scores above 1.0 only as often as the capture itself does (1%).
constexpr int kJoinWindow = 2;
constexpr double kQuantile = 0.99;

// The index percentile() (synthesizer.cpp) reads of n sorted values: floor(q (n - 1)).
std::size_t quantile_index(std::size_t n) { return static_cast<std::size_t>(kQuantile * static_cast<double>(n - 1)); }
}  // namespace

double max_angular_acceleration(std::span<const Quat> a, std::span<const Quat> b, std::span<const Quat> c, double dt) {
  SEGUE_ASSERT(a.size() == b.size() && b.size() == c.size(), "frames of different skeletons");
  double out = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const Vec3 w0 = quat_to_rotvec(quat_inv_mul(a[j], b[j])) / dt;
    const Vec3 w1 = quat_to_rotvec(quat_inv_mul(b[j], c[j])) / dt;
    out = std::max(out, length(w1 - w0) / dt);
  }
  return out;
}

std::vector<double> max_angular_acceleration(const Clip& c) {
  const int n = c.num_frames();
  std::vector<double> out(static_cast<std::size_t>(std::max(0, n)), 0.0);
  for (int f = 1; f + 1 < n; ++f) out[f] = max_angular_acceleration(c.rotations(f - 1), c.rotations(f), c.rotations(f + 1), c.frame_time());
  return out;
}

const std::vector<double>& JoinScale::windows(int clip) const {
  const auto u = static_cast<std::size_t>(clip);
  if (!made_[u]) {
    // Frames whose values are defined: 1..n-2; the max over kJoinWindow consecutive ones.
    const auto a = max_angular_acceleration(db_->clips[u]);
    std::vector<double> w;
    for (std::size_t f = 1; a.size() > 2 && f + kJoinWindow <= a.size() - 1; ++f)
      w.push_back(*std::max_element(a.begin() + static_cast<std::ptrdiff_t>(f), a.begin() + static_cast<std::ptrdiff_t>(f + kJoinWindow)));
    std::sort(w.begin(), w.end());
    windows_[u] = std::move(w);
    made_[u] = 1;
  }
  return windows_[u];
}

double JoinScale::pair(int a, int b) const {
  SEGUE_ASSERT(a >= 0 && b >= 0 && static_cast<std::size_t>(std::max(a, b)) < windows_.size(), "clip out of range");
  std::lock_guard lock(mutex_);
  const auto key = std::minmax(a, b);
  if (const auto it = pairs_.find(key); it != pairs_.end()) return it->second;
  const auto& x = windows(a);
  static const std::vector<double> none;
  const auto& y = a == b ? none : windows(b);
  double v = 0;
  if (const std::size_t n = x.size() + y.size(); n > 0) {
    // The k-th smallest of the union: walk down from the top of both, n - 1 - k steps.
    std::size_t i = x.size(), j = y.size();
    for (std::size_t m = n - 1 - quantile_index(n); m > 0; --m) {
      if (j == 0 || (i > 0 && x[i - 1] >= y[j - 1]))
        --i;
      else
        --j;
    }
    v = std::max(i > 0 ? x[i - 1] : 0.0, j > 0 ? y[j - 1] : 0.0);
  }
  pairs_.emplace(key, v);
  return v;
}

double JoinScale::capture() const {
  std::lock_guard lock(mutex_);
  std::vector<double> all;
  for (std::size_t c = 0; c < windows_.size(); ++c) {
    const auto& w = windows(static_cast<int>(c));
    all.insert(all.end(), w.begin(), w.end());
  }
  if (all.empty()) return 0;
  const std::size_t k = quantile_index(all.size());
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
  return all[k];
}

}  // namespace segue
