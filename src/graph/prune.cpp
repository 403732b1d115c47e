#include "segue/graph/prune.h"

#include <algorithm>
#include <unordered_map>
#include <cmath>

#include "segue/base/assert.h"

namespace segue {

// Long: iterative Tarjan (no recursion: millions of frames) over a CSR graph built in place; the
// algorithm's state machine reads best whole.
std::vector<int> largest_component(const FrameFeatures& f, const std::vector<Transition>& transitions, int* size, std::span<const std::uint8_t> allowed) {
  const int n = f.num_frames;
  SEGUE_ASSERT(allowed.empty() || allowed.size() == static_cast<std::size_t>(n), "largest_component: one flag per frame");
  const auto ok = [&](int i) { return allowed.empty() || allowed[i] != 0; };
  // Adjacency in CSR form: the within-clip successor first, then transitions.
  std::vector<int> deg(static_cast<std::size_t>(n) + 1, 0);
  auto next_in_clip = [&f, &ok](int i) {
    const int c = f.clip_of(i);
    return i + 1 < f.clip_start[static_cast<std::size_t>(c) + 1] && ok(i) && ok(i + 1) ? i + 1 : -1;
  };
  const auto edge_ok = [&](const Transition& t) { return ok(t.from) && ok(t.to); };
  for (int i = 0; i < n; ++i) deg[i] += next_in_clip(i) >= 0;
  for (const Transition& t : transitions) deg[t.from] += edge_ok(t);
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) start[static_cast<std::size_t>(i) + 1] = start[i] + deg[i];
  std::vector<int> adj(static_cast<std::size_t>(start[n]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i)
    if (const int nx = next_in_clip(i); nx >= 0) adj[fill[static_cast<std::size_t>(i)]++] = nx;
  for (const Transition& t : transitions)
    if (edge_ok(t)) adj[fill[static_cast<std::size_t>(t.from)]++] = t.to;

  // Iterative Tarjan.
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), comp(static_cast<std::size_t>(n), -1);
  std::vector<char> on_stack(static_cast<std::size_t>(n), 0);
  std::vector<int> stack, call;                           // Tarjan stack; DFS stack of frames
  std::vector<int> edge(static_cast<std::size_t>(n), 0);  // next edge to visit per frame
  int counter = 0, ncomp = 0, best = -1, best_size = 0;
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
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
        const int w = adj[edge[uv]++];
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
          on_stack[w] = 0;
          comp[w] = ncomp;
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
    for (int i = 0; i < n; ++i) out[i] = comp[i] == best ? 0 : -1;
  if (size) *size = best_size > 1 ? best_size : 0;
  return out;
}

SigmaModel SigmaModel::uniform(double sigma) {
  SigmaModel m;
  m.sigma_ = sigma;
  return m;
}

SigmaModel SigmaModel::per_clip(std::vector<double> variation, double factor) {
  SigmaModel m;
  m.variation_ = std::move(variation);
  m.factor_ = factor;
  if (m.variation_.empty()) m.sigma_ = 1;
  return m;
}

double SigmaModel::largest() const {
  if (variation_.empty()) return sigma_;
  return factor_ * *std::max_element(variation_.begin(), variation_.end());
}

double SigmaModel::typical() const {
  if (variation_.size() < 2) return variation_.empty() ? sigma_ : of(0, 0);
  std::vector<double> all;
  const int n = static_cast<int>(variation_.size());
  // At most 1,000 clips' pairs: a million values is enough for a median.
  const int step = std::max(1, n / 1000);
  for (int a = 0; a < n; a += step)
    for (int b = 0; b < n; b += step)
      if (a != b) all.push_back(of(a, b));
  if (all.empty()) return of(0, 0);
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
  return all[all.size() / 2];
}

SigmaModel sigma_of(const FrameFeatures& f, const CandidateScan& s, const TransitionOptions& o) {
  if (o.sigma) return SigmaModel::uniform(*o.sigma);
  if (o.sigma_rule == SigmaRule::Variation) {
    SEGUE_ASSERT(f.variation.size() + 1 == f.clip_start.size(), "sigma_of: features without the clips' variation");
    return SigmaModel::per_clip(f.variation, o.variation_factor > 0 ? o.variation_factor : kVariationFactor);
  }
  if (s.histogram.total() == 0) return SigmaModel::uniform(1.0);
  if (o.sigma_rule == SigmaRule::ClipPairs) {
    // Over the pairs the connect lists hold (each clip's nearest, both ways).
    std::vector<float> best;
    for (const Candidate& c : s.pair_best.entries()) best.push_back(c.distance);
    if (!best.empty()) {
      std::nth_element(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(best.size() / 2), best.end());
      return SigmaModel::uniform(std::max(1e-12, static_cast<double>(best[best.size() / 2])));
    }
    // One clip: fall through to the candidates' median.
    return SigmaModel::uniform(std::max(1e-12, s.histogram.quantile(0.5)));
  }
  return SigmaModel::uniform(std::max(1e-12, s.histogram.quantile(o.sigma_quantile)));
}

TransitionGraph prune_candidates(const FrameFeatures& f, const CandidateScan& scan, const TransitionOptions& o, std::span<const std::uint8_t> rules) {
  SEGUE_ASSERT(rules.empty() || rules.size() == static_cast<std::size_t>(f.num_frames), "prune_candidates: one rule byte per frame");
  const auto rule = [&](int row) { return rules.empty() ? std::uint8_t{0} : rules[row]; };
  // Annotations come first: what they forbid is not a transition at all (not counted by any rule).
  const auto forbidden = [&](const Candidate& c) { return (rule(c.from) & kNeverPlay) || (rule(c.to) & (kNeverPlay | kNoEnter)); };
  TransitionGraph g;
  g.counts.pairs = scan.pairs;
  g.counts.local_minima = scan.local_minima;
  g.counts.after_contacts = scan.after_contacts;
  g.sigmas = sigma_of(f, scan, o);
  g.sigma = g.sigmas.typical();
  // Each row's clip, once: every candidate asks for two.
  std::vector<int> clip_of_row(static_cast<std::size_t>(f.num_frames));
  for (std::size_t c = 0; c + 1 < f.clip_start.size(); ++c)
    std::fill(clip_of_row.begin() + f.clip_start[c], clip_of_row.begin() + f.clip_start[c + 1], static_cast<int>(c));
  const auto clip = [&](int row) { return clip_of_row[row]; };
  const auto sigma = [&](const Candidate& c) { return g.sigmas.of(clip(c.from), clip(c.to)); };
  const auto prob = [&](const Candidate& c) { return std::exp(-static_cast<double>(c.distance) / sigma(c)); };
  // threshold, trivial
  std::vector<Candidate> pass;
  long long after_threshold = 0;
  for (const Candidate& c : scan.candidates) {
    if (forbidden(c)) continue;
    if (o.prune_threshold && prob(c) < o.min_probability) continue;
    ++after_threshold;
    if (o.prune_trivial && clip(c.from) == clip(c.to) && c.to <= c.from + 1 + o.trivial_frames) continue;
    pass.push_back(c);
  }
  g.counts.after_threshold = o.prune_threshold ? after_threshold : scan.after_contacts;
  g.counts.after_trivial = static_cast<long long>(pass.size());
  // frame limit
  keep_best_per_frame(pass, o.max_per_frame);
  g.counts.after_frame_limit = static_cast<long long>(pass.size());
  // connect: each ordered pair of different clips' best candidate, if not kept already.
  if (o.connect_clips && o.prune_threshold) {
    std::vector<Candidate> add;
    std::vector<Candidate> bests = scan.pair_best.entries();
    // With annotations, a pair whose best candidate is forbidden falls back to its best allowed
    // candidate among the kept ones.
    if (!rules.empty()) {
      std::unordered_map<std::uint64_t, Candidate> allowed;
      const auto key = [&](const Candidate& c) { return static_cast<std::uint64_t>(clip(c.from)) << 32 | static_cast<std::uint32_t>(clip(c.to)); };
      for (const Candidate& c : bests)
        if (forbidden(c)) allowed.emplace(key(c), Candidate{0, 0, kNoCandidate});
      if (!allowed.empty())
        for (const Candidate& c : scan.candidates)
          if (const auto it = allowed.find(key(c)); it != allowed.end() && !forbidden(c) && better(c, it->second)) it->second = c;
      for (Candidate& c : bests)
        if (forbidden(c)) c = allowed.at(key(c));
    }
    for (const Candidate& c : bests) {
      if (c.distance >= kNoCandidate || static_cast<double>(c.distance) > o.connect_factor * g.sigmas.of(clip(c.from), clip(c.to)) || forbidden(c)) continue;
      if (!std::binary_search(pass.begin(), pass.end(), c, by_position)) add.push_back(c);
    }
    g.counts.connected = static_cast<long long>(add.size());
    pass.insert(pass.end(), add.begin(), add.end());
    std::sort(pass.begin(), pass.end(), by_position);
  }
  std::vector<Transition> kept;
  kept.reserve(pass.size());
  for (const Candidate& c : pass) kept.push_back({c.from, c.to, c.distance, static_cast<float>(prob(c))});
  // dead ends
  std::vector<std::uint8_t> playable;
  if (!rules.empty()) {
    playable.resize(rules.size());
    for (std::size_t i = 0; i < rules.size(); ++i) playable[i] = (rules[i] & kNeverPlay) ? 0 : 1;
  }
  g.component = largest_component(f, kept, &g.frames_in_largest, playable);
  if (o.prune_dead_ends) {
    std::vector<Transition> inside;
    for (const Transition& t : kept)
      if (g.component[t.from] == 0 && g.component[t.to] == 0) inside.push_back(t);
    kept.swap(inside);
  }
  g.counts.after_dead_ends = static_cast<long long>(kept.size());
  g.transitions = std::move(kept);
  return g;
}

double floor_probability(const TransitionOptions& o) { return o.prune_local_maxima ? std::min(o.keep_probability, o.min_probability) : o.min_probability; }

}  // namespace segue
