#include "segue/graph/clusters.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "segue/base/assert.h"
#include "segue/base/parallel.h"

namespace segue {

namespace {
// Rows are padded with zeros to a multiple of this many floats, the width dist2 works in.
constexpr int kLanes = 16;

// The embedding (see the header), one row of `dims` floats per frame (`dims` a multiple of
// kLanes; the padding is zero).
std::vector<float> embed(const FrameFeatures& f, int& dims) {
  const auto J = static_cast<std::size_t>(f.num_joints);
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < J; ++k)
    if (f.weights.joint[k] > 0) active.push_back(k);
  const int used = static_cast<int>(1 + 4 * active.size() + 3 + 3 * active.size());
  dims = (used + kLanes - 1) / kLanes * kLanes;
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
// Squared distance of two padded rows. kLanes running sums (which the compiler keeps in vector
// registers), then added pairwise in a fixed order: the result depends on the rows only, never on
// the machine or the threads. Cost: d / kLanes vector steps; the assignment pass is frames x
// clusters of these, so one sum in a single register (a chain of dependent adds, about 4 cycles
// each) made clustering most of the hour's "features" stage.
float dist2(const float* a, const float* b, int d) {
  float acc[kLanes] = {};
  for (int k = 0; k < d; k += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const float e = a[k + l] - b[k + l];
      acc[l] += e * e;
    }
  for (int w = kLanes / 2; w >= 1; w /= 2)
    for (int l = 0; l < w; ++l) acc[l] += acc[l + w];
  return acc[0];
}
}  // namespace

int cluster_count(const ClusterOptions& o, int frames) {
  if (o.clusters > 0) return std::min(o.clusters, std::max(1, frames));
  return std::clamp(static_cast<int>(std::lround(std::sqrt(frames / 32.0))), std::min(2, std::max(1, frames)), 32);
}

// Long: k-means++ seeding and Lloyd's iterations, over threads in fixed chunks that share the
// buffers which make every thread count give the same clusters.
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
  const int threads = worker_threads(o.threads);
  // The total of `nearest` is summed per fixed chunk of frames, then the chunks in order: the
  // same sum for any number of threads.
  constexpr int kChunk = 4096;
  const int chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> chunk_total(static_cast<std::size_t>(chunks));
  for (int c = 0; c < k; ++c) {
    std::copy(row(pick), row(pick) + d, centre.data() + static_cast<std::size_t>(c) * D);
    const float* cc = centre.data() + static_cast<std::size_t>(c) * D;
    parallel_for(0, chunks, 1, threads, [&](long long q0, long long q1) {
      for (long long q = q0; q < q1; ++q) {
        double t = 0;
        for (long long i = q * kChunk, e = std::min<long long>(n, (q + 1) * kChunk); i < e; ++i) {
          float& m = nearest[i];
          m = std::min(m, dist2(row(static_cast<int>(i)), cc, d));
          t += static_cast<double>(m);
        }
        chunk_total[q] = t;
      }
    });
    if (c + 1 == k) break;
    double total = 0;
    for (const double t : chunk_total) total += t;
    double u = uniform() * total;
    pick = n - 1;
    for (int i = 0; i < n; ++i)
      if ((u -= static_cast<double>(nearest[i])) <= 0) {
        pick = i;
        break;
      }
  }
  // Lloyd iterations: assign in parallel, then recompute the centres (an empty cluster keeps its centre).
  out.of.assign(n, -1);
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
          if (out.of[i] != best) {
            out.of[i] = best;
            ++changed[t];
          }
        }
      }
    });
    ++out.iterations;
    long long moved = 0;
    for (const long long c : changed) moved += c;
    if (moved == 0) break;
    // The means, split over threads by dimension: each sum still adds its frames in order.
    std::vector<double> sum(static_cast<std::size_t>(k) * D, 0.0);
    std::vector<int> count(static_cast<std::size_t>(k), 0);
    for (int i = 0; i < n; ++i) ++count[out.of[static_cast<std::size_t>(i)]];
    parallel_for(0, d / kLanes, 1, threads, [&](long long g0, long long g1) {
      const auto q0 = static_cast<std::size_t>(g0 * kLanes), q1 = static_cast<std::size_t>(g1 * kLanes);
      for (int i = 0; i < n; ++i) {
        const auto c = static_cast<std::size_t>(out.of[i]);
        const float* r = row(i);
        for (std::size_t q = q0; q < q1; ++q) sum[c * D + q] += static_cast<double>(r[q]);
      }
    });
    for (std::size_t c = 0; c < static_cast<std::size_t>(k); ++c)
      if (count[c] > 0)
        for (std::size_t q = 0; q < D; ++q) centre[c * D + q] = static_cast<float>(sum[c * D + q] / count[c]);
  }
  out.size.assign(k, 0);
  for (const int c : out.of) ++out.size[c];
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
