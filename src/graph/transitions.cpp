#include "segue/graph/transitions.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "segue/base/parallel.h"
#include "segue/clip/fk.h"

namespace segue {

std::vector<int> largest_component(const FrameFeatures& f, const std::vector<Transition>& transitions, int* size) {
  const int n = f.num_frames;
  // Adjacency in CSR form: the within-clip successor first, then transitions.
  std::vector<int> deg(static_cast<std::size_t>(n) + 1, 0);
  auto next_in_clip = [&f](int i) {
    const int c = f.clip_of(i);
    return i + 1 < f.clip_start[static_cast<std::size_t>(c) + 1] ? i + 1 : -1;
  };
  for (int i = 0; i < n; ++i) deg[static_cast<std::size_t>(i)] += next_in_clip(i) >= 0;
  for (const Transition& t : transitions) ++deg[static_cast<std::size_t>(t.from)];
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) start[static_cast<std::size_t>(i) + 1] = start[static_cast<std::size_t>(i)] + deg[static_cast<std::size_t>(i)];
  std::vector<int> adj(static_cast<std::size_t>(start[static_cast<std::size_t>(n)]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i)
    if (const int nx = next_in_clip(i); nx >= 0) adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++)] = nx;
  for (const Transition& t : transitions) adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(t.from)]++)] = t.to;

  // Iterative Tarjan.
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), comp(static_cast<std::size_t>(n), -1);
  std::vector<char> on_stack(static_cast<std::size_t>(n), 0);
  std::vector<int> stack, call;        // Tarjan stack; DFS stack of frames
  std::vector<int> edge(static_cast<std::size_t>(n), 0);  // next edge to visit per frame
  int counter = 0, ncomp = 0, best = -1, best_size = 0;
  for (int root = 0; root < n; ++root) {
    if (index[static_cast<std::size_t>(root)] >= 0) continue;
    call.push_back(root);
    while (!call.empty()) {
      const int v = call.back();
      const auto uv = static_cast<std::size_t>(v);
      if (index[uv] < 0) {
        index[uv] = low[uv] = counter++;
        stack.push_back(v);
        on_stack[uv] = 1;
        edge[uv] = start[uv];
      }
      bool descended = false;
      while (edge[uv] < start[uv + 1]) {
        const int w = adj[static_cast<std::size_t>(edge[uv]++)];
        const auto uw = static_cast<std::size_t>(w);
        if (index[uw] < 0) {
          call.push_back(w);
          descended = true;
          break;
        }
        if (on_stack[uw]) low[uv] = std::min(low[uv], index[uw]);
      }
      if (descended) continue;
      if (low[uv] == index[uv]) {
        int count = 0, w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(w)] = 0;
          comp[static_cast<std::size_t>(w)] = ncomp;
          ++count;
        } while (w != v);
        if (count > best_size) {
          best_size = count;
          best = ncomp;
        }
        ++ncomp;
      }
      call.pop_back();
      if (!call.empty()) {
        const auto up = static_cast<std::size_t>(call.back());
        low[up] = std::min(low[up], low[uv]);
      }
    }
  }
  std::vector<int> out(static_cast<std::size_t>(n), -1);
  // A single frame without a self loop is not a cycle: a component must hold an edge.
  if (best_size > 1)
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = comp[static_cast<std::size_t>(i)] == best ? 0 : -1;
  if (size) *size = best_size > 1 ? best_size : 0;
  return out;
}

TransitionGraph build_transitions(const FrameFeatures& f, const std::vector<std::uint8_t>& contacts, const TransitionOptions& o) {
  TransitionGraph g;
  const int n = f.num_frames;
  const DistanceKernel kernel(f);
  if (n == 0) return g;
  // Candidates: (i, j) with i + 1 in i's clip; distance D_{i+1, j}. Rows r = i + 1 are computed in
  // blocks with a one-row halo on each side for the 3 x 3 local-minimum test (neighbours must be in
  // the same pair of clips).
  struct Cand {
    int from, to;
    float d;
  };
  std::vector<Cand> cands;
  std::mutex mu;
  constexpr int kRows = 32;
  const int blocks = (n + kRows - 1) / kRows;
  // Without the local-maxima rule every pair below the threshold is a candidate: sigma must be
  // known up front (from a local-minima pass when not given) to cut during the scan.
  float cut = 3.0e38f;
  double probe_sigma = 0;
  if (!o.prune_local_maxima) {
    double sigma = o.sigma;
    if (sigma <= 0) {
      TransitionOptions probe = o;
      probe.prune_local_maxima = true;
      sigma = build_transitions(f, contacts, probe).sigma;
    }
    if (o.prune_threshold) cut = static_cast<float>(-sigma * std::log(o.min_probability));
    probe_sigma = sigma;
  }
  parallel_for(0, blocks, 1, o.threads, [&](long long b0, long long b1) {
    std::vector<float> buf(static_cast<std::size_t>(kRows + 2) * static_cast<std::size_t>(n));
    std::vector<Cand> local;
    for (long long b = b0; b < b1; ++b) {
      const int r0 = static_cast<int>(b) * kRows, r1 = std::min(n, r0 + kRows);
      const int h0 = std::max(0, r0 - 1), h1 = std::min(n, r1 + 1);
      kernel.block(h0, h1, 0, n, buf);
      auto D = [&](int r, int j) { return buf[static_cast<std::size_t>(r - h0) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)]; };
      for (int r = std::max(r0, 1); r < r1; ++r) {
        const int i = r - 1;
        const int ci = f.clip_of(i);
        if (f.clip_of(r) != ci) continue;  // i is its clip's last frame: nothing follows it
        for (int j = 0; j < n; ++j) {
          const float d = D(r, j);
          if (o.prune_local_maxima) {
            const int cj = f.clip_of(j);
            bool minimum = true;
            for (int dr = -1; dr <= 1 && minimum; ++dr) {
              const int rr = r + dr;
              if (rr < h0 || rr >= h1 || rr - 1 < 0 || f.clip_of(rr - 1) != ci || f.clip_of(rr) != ci) continue;
              for (int dj = -1; dj <= 1; ++dj) {
                const int jj = j + dj;
                if ((dr == 0 && dj == 0) || jj < 0 || jj >= n || f.clip_of(jj) != cj) continue;
                const float e = D(rr, jj);
                // Ties broken by position so a flat valley keeps exactly one candidate.
                if (e < d || (e == d && (dr < 0 || (dr == 0 && dj < 0)))) {
                  minimum = false;
                  break;
                }
              }
            }
            if (!minimum) continue;
          } else if (d > cut) {
            continue;
          }
          local.push_back({i, j, d});
        }
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    cands.insert(cands.end(), local.begin(), local.end());
  });
  g.counts.pairs = static_cast<long long>(n) * n;
  g.counts.local_minima = static_cast<long long>(cands.size());
  // sigma from the data: the median candidate distance (excluding self pairs i + 1 == j).
  if (o.sigma > 0) {
    g.sigma = o.sigma;
  } else if (probe_sigma > 0) {
    g.sigma = probe_sigma;
  } else {
    std::vector<float> ds;
    for (const Cand& c : cands)
      if (c.to != c.from + 1) ds.push_back(c.d);
    if (!ds.empty()) {
      std::nth_element(ds.begin(), ds.begin() + static_cast<std::ptrdiff_t>(ds.size() / 2), ds.end());
      g.sigma = std::max(1e-12, static_cast<double>(ds[ds.size() / 2]));
    } else {
      g.sigma = 1;
    }
  }
  std::vector<Transition> kept;
  long long after_contacts = 0, after_threshold = 0, after_trivial = 0;
  for (const Cand& c : cands) {
    if (c.to == c.from + 1) continue;  // that is simply playing on
    if (o.prune_contacts && !contacts.empty() && contacts[static_cast<std::size_t>(c.from) + 1] != contacts[static_cast<std::size_t>(c.to)]) continue;
    ++after_contacts;
    const double p = std::exp(-static_cast<double>(c.d) / g.sigma);
    if (o.prune_threshold && p < o.min_probability) continue;
    ++after_threshold;
    if (o.prune_trivial && f.clip_of(c.from) == f.clip_of(c.to) && c.to <= c.from + 1 + o.trivial_frames) continue;
    ++after_trivial;
    kept.push_back({c.from, c.to, c.d, static_cast<float>(p)});
  }
  g.counts.after_contacts = after_contacts;
  g.counts.after_threshold = after_threshold;
  g.counts.after_trivial = after_trivial;
  std::sort(kept.begin(), kept.end(), [](const Transition& a, const Transition& b) { return a.from != b.from ? a.from < b.from : a.to < b.to; });
  g.component = largest_component(f, kept, &g.frames_in_largest);
  if (o.prune_dead_ends) {
    std::vector<Transition> inside;
    for (const Transition& t : kept)
      if (g.component[static_cast<std::size_t>(t.from)] == 0 && g.component[static_cast<std::size_t>(t.to)] == 0) inside.push_back(t);
    kept.swap(inside);
  }
  g.counts.after_dead_ends = static_cast<long long>(kept.size());
  g.transitions = std::move(kept);
  return g;
}

std::vector<std::uint8_t> foot_contacts(const Skeleton& s, const Clip& c, int lf, int rf, double height, double speed) {
  const int n = c.num_frames();
  std::vector<std::array<Vec3, 2>> p(static_cast<std::size_t>(n));
  double ground = 1e300;
  for (int f = 0; f < n; ++f) {
    const auto wp = fk_positions(s, c, f);
    p[static_cast<std::size_t>(f)] = {wp[static_cast<std::size_t>(lf)], wp[static_cast<std::size_t>(rf)]};
    ground = std::min({ground, wp[static_cast<std::size_t>(lf)].y, wp[static_cast<std::size_t>(rf)].y});
  }
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(n), 0), out(static_cast<std::size_t>(n), 0);
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    for (int k = 0; k < 2; ++k) {
      const Vec3 d = p[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)] - p[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)];
      const double v = b > a ? length(Vec3{d.x, 0, d.z}) / ((b - a) * c.frame_time()) : 0.0;
      if (p[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)].y - ground < height && v < speed) raw[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << k);
    }
  }
  // Median of 5 per foot bit.
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 2; ++k) {
      int on = 0, total = 0;
      for (int d = -2; d <= 2; ++d) {
        const int g = std::clamp(f + d, 0, n - 1);
        on += (raw[static_cast<std::size_t>(g)] >> k) & 1;
        ++total;
      }
      if (2 * on > total) out[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << k);
    }
  return out;
}

}  // namespace segue
