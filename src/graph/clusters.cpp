#include "segue/graph/clusters.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "segue/base/assert.h"
#include "segue/base/parallel.h"

namespace segue {

namespace {
// The embedding (see the header), one row of `dims` floats per frame.
std::vector<float> embed(const FrameFeatures& f, int& dims) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < J; ++k)
    if (f.weights.joint[k] > 0) active.push_back(k);
  dims = static_cast<int>(1 + 4 * active.size() + 3 + 3 * active.size());
  const double u = f.weights.length_unit, sh = std::sqrt(f.weights.height) * u, snu = std::sqrt(f.weights.nu);
  std::vector<float> x(static_cast<std::size_t>(f.num_frames) * static_cast<std::size_t>(dims));
  for (int i = 0; i < f.num_frames; ++i) {
    float* o = x.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(dims);
    const auto ui = static_cast<std::size_t>(i);
    *o++ = static_cast<float>(sh * f.height[ui]);
    for (const std::size_t k : active) {
      const double w = std::sqrt(f.weights.joint[k]);
      const Quat q = f.rotation[ui * J + k];
      *o++ = static_cast<float>(w * q.w), *o++ = static_cast<float>(w * q.x), *o++ = static_cast<float>(w * q.y), *o++ = static_cast<float>(w * q.z);
    }
    const Vec3 v = f.root_velocity[ui];
    *o++ = static_cast<float>(snu * u * v.x), *o++ = static_cast<float>(snu * u * v.y), *o++ = static_cast<float>(snu * u * v.z);
    for (const std::size_t k : active) {
      const double w = snu * std::sqrt(f.weights.joint[k]);
      const Vec3 a = f.angular_velocity[ui * J + k];
      *o++ = static_cast<float>(w * a.x), *o++ = static_cast<float>(w * a.y), *o++ = static_cast<float>(w * a.z);
    }
  }
  return x;
}
float dist2(const float* a, const float* b, int d) {
  float s = 0;
  for (int k = 0; k < d; ++k) {
    const float e = a[k] - b[k];
    s += e * e;
  }
  return s;
}
}  // namespace

int cluster_count(const ClusterOptions& o, int frames) {
  if (o.clusters > 0) return std::min(o.clusters, std::max(1, frames));
  return std::clamp(static_cast<int>(std::lround(std::sqrt(frames / 32.0))), std::min(2, std::max(1, frames)), 32);
}

PoseClusters cluster_poses(const FrameFeatures& f, const ClusterOptions& o) {
  PoseClusters out;
  const int n = f.num_frames;
  if (n == 0) return out;
  int d = 0;
  const std::vector<float> x = embed(f, d);
  const auto D = static_cast<std::size_t>(d);
  const int k = cluster_count(o, n);
  out.count = k;
  const auto row = [&](int i) { return x.data() + static_cast<std::size_t>(i) * D; };
  // k-means++ seeding: each next centre drawn in proportion to the squared distance to the nearest.
  std::mt19937_64 rng(o.seed);
  const auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<float> centre(static_cast<std::size_t>(k) * D);
  std::vector<float> nearest(static_cast<std::size_t>(n), 3.4e38f);
  int pick = static_cast<int>(uniform() * n) % n;
  for (int c = 0; c < k; ++c) {
    std::copy(row(pick), row(pick) + d, centre.data() + static_cast<std::size_t>(c) * D);
    double total = 0;
    for (int i = 0; i < n; ++i) {
      nearest[static_cast<std::size_t>(i)] = std::min(nearest[static_cast<std::size_t>(i)], dist2(row(i), centre.data() + static_cast<std::size_t>(c) * D, d));
      total += static_cast<double>(nearest[static_cast<std::size_t>(i)]);
    }
    if (c + 1 == k) break;
    double u = uniform() * total;
    pick = n - 1;
    for (int i = 0; i < n; ++i)
      if ((u -= static_cast<double>(nearest[static_cast<std::size_t>(i)])) <= 0) {
        pick = i;
        break;
      }
  }
  // Lloyd iterations: assign in parallel, then recompute the centres (an empty cluster keeps its centre).
  out.of.assign(static_cast<std::size_t>(n), -1);
  const int threads = worker_threads(o.threads);
  for (int it = 0; it < std::max(1, o.iterations); ++it) {
    std::vector<long long> changed(static_cast<std::size_t>(threads), 0);
    parallel_for(0, threads, 1, threads, [&](long long t0, long long t1) {
      for (long long t = t0; t < t1; ++t) {
        const long long a = n * t / threads, b = n * (t + 1) / threads;
        for (long long i = a; i < b; ++i) {
          int best = 0;
          float bd = 3.4e38f;
          for (int c = 0; c < k; ++c) {
            const float e = dist2(row(static_cast<int>(i)), centre.data() + static_cast<std::size_t>(c) * D, d);
            if (e < bd) bd = e, best = c;
          }
          if (out.of[static_cast<std::size_t>(i)] != best) {
            out.of[static_cast<std::size_t>(i)] = best;
            ++changed[static_cast<std::size_t>(t)];
          }
        }
      }
    });
    ++out.iterations;
    long long moved = 0;
    for (const long long c : changed) moved += c;
    if (moved == 0) break;
    std::vector<double> sum(static_cast<std::size_t>(k) * D, 0.0);
    std::vector<int> count(static_cast<std::size_t>(k), 0);
    for (int i = 0; i < n; ++i) {
      const auto c = static_cast<std::size_t>(out.of[static_cast<std::size_t>(i)]);
      ++count[c];
      for (std::size_t q = 0; q < D; ++q) sum[c * D + q] += static_cast<double>(row(i)[q]);
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(k); ++c)
      if (count[c] > 0)
        for (std::size_t q = 0; q < D; ++q) centre[c * D + q] = static_cast<float>(sum[c * D + q] / count[c]);
  }
  out.size.assign(static_cast<std::size_t>(k), 0);
  for (const int c : out.of) ++out.size[static_cast<std::size_t>(c)];
  return out;
}

ClusterAgreement cluster_agreement(const std::vector<int>& clusters, const std::vector<int>& labels) {
  SEGUE_ASSERT(clusters.size() == labels.size(), "cluster_agreement: one label per frame");
  ClusterAgreement a;
  const std::size_t n = clusters.size();
  if (n == 0) return a;
  std::map<std::pair<int, int>, long long> table;
  std::map<int, long long> rows, cols;
  for (std::size_t i = 0; i < n; ++i) {
    ++table[{clusters[i], labels[i]}];
    ++rows[clusters[i]];
    ++cols[labels[i]];
  }
  std::map<int, long long> majority;
  for (const auto& [key, c] : table) majority[key.first] = std::max(majority[key.first], c);
  long long pure = 0;
  for (const auto& [c, m] : majority) pure += m;
  a.purity = static_cast<double>(pure) / static_cast<double>(n);
  const auto pairs = [](long long m) { return static_cast<double>(m) * static_cast<double>(m - 1) / 2; };
  double index = 0, sa = 0, sb = 0;
  for (const auto& [key, c] : table) index += pairs(c);
  for (const auto& [r, c] : rows) sa += pairs(c);
  for (const auto& [r, c] : cols) sb += pairs(c);
  const double expected = sa * sb / pairs(static_cast<long long>(n)), top = 0.5 * (sa + sb);
  a.adjusted_rand = top == expected ? 1.0 : (index - expected) / (top - expected);
  return a;
}

}  // namespace segue
