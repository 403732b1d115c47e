#include "segue/eval/inbetween.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "segue/clip/fk.h"
#include "segue/clip/heading.h"
#include "segue/clip/units.h"
#include "segue/match/features.h"
#include "segue/math/damper.h"
#include "segue/synth/ground.h"
#include "segue/synth/matching.h"
#include "segue/synth/stream.h"

namespace segue {

namespace {

Ground ground_of(const Clip& c, int f) {
  const Vec3 p = c.translation(f, 0);
  return {heading_of(c.rotation(f, 0)), p.x, p.z};
}

// Global rotations and positions of `count` frames of `c` from `first`, in the frame of `g`
// (its heading turned to +Z, its ground point at the origin), appended (frames x joints).
void unified(const Skeleton& sk, const Clip& c, int first, int count, const Ground& g, std::vector<Quat>& q, std::vector<Vec3>& p) {
  const int J = sk.num_joints();
  std::vector<Quat> wr(static_cast<std::size_t>(J));
  std::vector<Vec3> wp(static_cast<std::size_t>(J));
  const Ground inv = inverse(g);
  const Quat turn = quat_from_axis_index(1, -g.yaw);
  for (int f = first; f < first + count; ++f) {
    fk_frame(sk, c.rotations(f), c.translations(f), wr, wp);
    for (int j = 0; j < J; ++j) {
      q.push_back(quat_normalize(turn * wr[static_cast<std::size_t>(j)]));
      p.push_back(apply(inv, wp[static_cast<std::size_t>(j)]));
    }
  }
}

struct Stats {
  std::vector<double> mean, std;  // per joint coordinate (joints x 3)
};

// LAFAN1's x_mean and x_std: over the database's windows (the same length and stride), unified
// at their last seed frame.
Stats position_stats(const MotionDatabase& db, int length, const InbetweenOptions& o) {
  const int J = db.skeleton.num_joints();
  std::vector<double> s(static_cast<std::size_t>(3 * J)), s2(s.size());
  double n = 0;
  std::vector<Quat> q;
  std::vector<Vec3> p;
  for (const Clip& c : db.clips)
    for (int w = 0; w + length <= c.num_frames(); w += o.stride) {
      q.clear();
      p.clear();
      unified(db.skeleton, c, w, length, ground_of(c, w + o.past - 1), q, p);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const std::size_t j = i % static_cast<std::size_t>(J);
        const double v[3] = {p[i].x, p[i].y, p[i].z};
        for (int a = 0; a < 3; ++a) {
          s[3 * j + static_cast<std::size_t>(a)] += v[a];
          s2[3 * j + static_cast<std::size_t>(a)] += v[a] * v[a];
        }
      }
      n += length;
    }
  Stats out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double m = n > 0 ? s[i] / n : 0;
    out.mean.push_back(m);
    out.std.push_back(std::max(1e-6, n > 0 ? std::sqrt(std::max(0.0, s2[i] / n - m * m)) : 1.0));
  }
  return out;
}

Clip zero_velocity(const Clip& c, int seed, int gap) {
  Clip out(c.num_joints(), gap, c.frame_time());
  for (int k = 0; k < gap; ++k) {
    std::copy(c.rotations(seed).begin(), c.rotations(seed).end(), out.rotations(k).begin());
    std::copy(c.translations(seed).begin(), c.translations(seed).end(), out.translations(k).begin());
  }
  return out;
}

Clip interpolation(const Clip& c, int seed, int gap) {
  const int target = seed + gap + 1;
  Clip out(c.num_joints(), gap, c.frame_time());
  for (int k = 0; k < gap; ++k) {
    const double a = static_cast<double>(k + 1) / (gap + 1);
    for (int j = 0; j < c.num_joints(); ++j) {
      out.rotation(k, j) = quat_slerp(c.rotation(seed, j), c.rotation(target, j), a);
      out.translation(k, j) = c.translation(seed, j) * (1 - a) + c.translation(target, j) * a;
    }
  }
  return out;
}

// The database methods: queries like matching's, a beam search over the graph, and the joins.
class FromDatabase {
 public:
  FromDatabase(const MotionDatabase& db, std::shared_ptr<const MatchSearch> search, const InbetweenOptions& o)
      : db_(db),
        search_(std::move(search)),
        o_(o),
        rows_(db),
        joints_(*schema_joints(db.match_schema, db.skeleton)),
        unit_m_(standard_metres_per_unit(db.skeleton)) {
    std::size_t at = 0;
    trajectory_value_.assign(static_cast<std::size_t>(db.match_schema.values()), 0);
    for (const auto& ch : db.match_schema.channels) {
      for (int v = 0; v < ch.values(); ++v) trajectory_value_[at + static_cast<std::size_t>(v)] = ch.is_trajectory();
      at += static_cast<std::size_t>(ch.values());
    }
  }

  // Features of every frame of a held-out clip (computed once per clip).
  void set_clip(const Clip& c) {
    raw_.clear();
    clip_match_features(db_.skeleton, c, db_.match_schema, joints_, raw_);
  }

  Clip predict(const Clip& c, int seed, int gap, bool graph) const {
    const int target = seed + gap + 1, G = gap + 1;
    const Ground gs = ground_of(c, seed), gt = ground_of(c, target);
    const auto starts = start_rows(c, seed, gap, gs, gt);
    std::vector<int> rows;
    Ground m0{};
    if (graph) {
      rows = search(starts, G, gs, gt, target, m0);
    } else {
      const int r = starts.front().row;
      m0 = compose(gs, inverse(rows_.ground(r)));
      rows.push_back(r);
      while (static_cast<int>(rows.size()) <= G) rows.push_back(next_of(rows.back()));
    }
    return joined(c, seed, gap, rows, m0);
  }

 private:
  // The last seed frame's features with its future trajectory replaced by the straight line to the
  // target (the target is known; the clip's own future is what is asked for).
  std::vector<MatchIndex::Match> start_rows(const Clip& c, int seed, int gap, const Ground& gs, const Ground& gt) const {
    const MatchSchema& schema = db_.match_schema;
    const std::size_t V = static_cast<std::size_t>(schema.values());
    std::vector<float> q(raw_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(seed) * V),
                         raw_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(seed + 1) * V));
    const CharacterFrame me{gs.yaw, gs.x, gs.z};
    double lx, lz;
    me.to_local(gt.x, gt.z, lx, lz);
    const double dh = std::remainder(gt.yaw - gs.yaw, 2 * kPi), T = (gap + 1) * c.frame_time();
    std::size_t at = 0;
    for (const auto& ch : schema.channels) {
      for (std::size_t k = 0; ch.is_trajectory() && k < ch.times.size(); ++k) {
        if (ch.times[k] <= 0) continue;
        const double a = std::min(1.0, ch.times[k] / T);
        if (ch.kind == ChannelKind::TrajectoryPosition) {
          q[at + 2 * k] = static_cast<float>(a * lx);
          q[at + 2 * k + 1] = static_cast<float>(a * lz);
        } else {
          q[at + 2 * k] = static_cast<float>(std::sin(a * dh));
          q[at + 2 * k + 1] = static_cast<float>(std::cos(a * dh));
        }
      }
      at += static_cast<std::size_t>(ch.values());
    }
    std::vector<float> n(V);
    search_->normalization().apply(q, n);
    auto best = search_->index().best(n, o_.starts);
    if (best.empty()) best.push_back({0, 0});
    return best;
  }

  int next_of(int row) const {
    if (rows_.can_play_on(row)) return row + 1;
    const Transition* pick = nullptr;
    for (auto it = std::lower_bound(db_.transitions.begin(), db_.transitions.end(), row, [](const Transition&t, int r) { return t.from < r; });
         it != db_.transitions.end() && it->from == row; ++it)
      if (!pick || it->probability > pick->probability) pick = &*it;
    return pick ? pick->to : row;
  }

  struct Node {
    std::vector<int> rows;
    Ground m;
    double start_cost;
  };

  // The end's fit: root (metres, squared), heading (1 - cos), and the pose (the end row's
  // normalized pose features against the target frame's, as matching compares them).
  double end_cost(const Node& n, const Ground& gt, const std::vector<float>& target_pose) const {
    const Ground e = compose(n.m, rows_.ground(n.rows.back()));
    const double u = unit_m_, dx = (e.x - gt.x) * u, dz = (e.z - gt.z) * u;
    const auto f = search_->index().features(n.rows.back());
    double pose = 0;
    for (std::size_t i = 0; i < target_pose.size(); ++i)
      if (!trajectory_value_[i]) pose += static_cast<double>((f[i] - target_pose[i]) * (f[i] - target_pose[i]));
    return dx * dx + dz * dz + (1 - std::cos(e.yaw - gt.yaw)) + 0.05 * pose + 0.05 * n.start_cost;
  }

  // Long: the beam search and its bookkeeping in one place (steps, moves, pruning by the root's
  // distance to the straight line, the end's fit), as path following's.
  std::vector<int> search(const std::vector<MatchIndex::Match>& starts, int G, const Ground& gs, const Ground& gt, int target, Ground& m0) const {
    const std::size_t V = static_cast<std::size_t>(db_.match_schema.values());
    std::vector<float> target_pose(V);
    search_->normalization().apply(std::span<const float>(raw_).subspan(static_cast<std::size_t>(target) * V, V), target_pose);
    std::vector<Node> beam;
    for (const auto& s : starts) beam.push_back({{s.row}, compose(gs, inverse(rows_.ground(s.row))), static_cast<double>(s.cost)});
    const double u = unit_m_;
    const auto line_cost = [&](const Node& n) {
      const double a = static_cast<double>(n.rows.size() - 1) / G;
      const Ground e = compose(n.m, rows_.ground(n.rows.back()));
      const double dx = (e.x - (gs.x + a * (gt.x - gs.x))) * u, dz = (e.z - (gs.z + a * (gt.z - gs.z))) * u;
      return dx * dx + dz * dz + 0.05 * n.start_cost;
    };
    while (static_cast<int>(beam.front().rows.size()) <= G) {
      std::vector<Node> next;
      for (const Node& b : beam) {
        const int r = b.rows.back();
        std::vector<int> moves{-1};
        std::vector<const Transition*> opts;
        for (auto it = std::lower_bound(db_.transitions.begin(), db_.transitions.end(), r, [](const Transition&t, int x) { return t.from < x; });
             it != db_.transitions.end() && it->from == r; ++it)
          if (rows_.in_scc(it->to)) opts.push_back(&*it);
        std::sort(opts.begin(), opts.end(), [](const Transition* x, const Transition* y) { return x->probability > y->probability; });
        for (std::size_t k = 0; k < opts.size() && static_cast<int>(k) < o_.options; ++k) moves.push_back(opts[k]->to);
        const int steps = std::min(o_.step, G + 1 - static_cast<int>(b.rows.size()));
        for (const int mv : moves) {
          if (mv < 0 && !rows_.can_play_on(r)) continue;
          Node n = b;
          if (mv >= 0) {
            n.m = rows_.jump(n.m, r, mv);
            n.rows.push_back(mv);
          } else {
            n.rows.push_back(r + 1);
          }
          for (int k = 1; k < steps; ++k) {
            const int at = n.rows.back(), to = next_of(at);
            if (to != at + 1) n.m = rows_.jump(n.m, at, to);
            n.rows.push_back(to);
          }
          next.push_back(std::move(n));
        }
      }
      if (next.empty()) break;
      const bool last = static_cast<int>(next.front().rows.size()) > G;
      std::vector<double> score(next.size());
      for (std::size_t i = 0; i < next.size(); ++i) score[i] = last ? end_cost(next[i], gt, target_pose) : line_cost(next[i]);
      std::vector<std::size_t> order(next.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return score[a] < score[b]; });
      beam.clear();
      for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < o_.beam; ++i) beam.push_back(std::move(next[order[i]]));
    }
    Node& best = beam.front();
    while (static_cast<int>(best.rows.size()) <= G) best.rows.push_back(next_of(best.rows.back()));  // a search that found no move
    m0 = compose(gs, inverse(rows_.ground(best.rows.front())));
    return best.rows;
  }

  // The rows as frames (inertialized joins, locked feet), started from the last seed frame and ending on
  // the target: rows[0] stands where the last seed frame does, rows[G] where the target does.
  Clip joined(const Clip& c, int seed, int gap, const std::vector<int>& rows, const Ground& m0) const {
    const int G = gap + 1, J = c.num_joints();
    MotionStream s(db_, StreamOptions{});
    Clip out(J, G + 1, c.frame_time());
    s.start(rows[0], m0);
    s.copy_to(out, 0);
    for (int k = 1; k <= G; ++k) {
      s.push(rows[static_cast<std::size_t>(k)]);
      s.copy_to(out, k);
    }
    const double dt = c.frame_time(), y = halflife_to_spring(0.1);
    const auto decay = [&](const Vec3& x0, const Vec3& v0, double t) { return (x0 + (v0 + x0 * y) * t) * std::exp(-y * t); };
    // The last seed frame's offsets (and their rates) against the first frame, decaying.
    std::vector<Vec3> ox(static_cast<std::size_t>(J)), ov(static_cast<std::size_t>(J));
    const int before = std::max(0, seed - 1);
    for (int j = 0; j < J; ++j) {
      ox[j] = quat_to_rotvec(c.rotation(seed, j) * quat_conj(out.rotation(0, j)));
      const Vec3 vs = quat_to_rotvec(c.rotation(seed, j) * quat_conj(c.rotation(before, j))) / dt,
                 vo = quat_to_rotvec(out.rotation(1, j) * quat_conj(out.rotation(0, j))) / dt;
      ov[j] = seed > 0 ? vs - vo : Vec3{};
    }
    const Vec3 rx = c.translation(seed, 0) - out.translation(0, 0),
               rv = seed > 0 ? (c.translation(seed, 0) - c.translation(before, 0)) / dt - (out.translation(1, 0) - out.translation(0, 0)) / dt : Vec3{};
    for (int k = 0; k <= G; ++k) {
      for (int j = 0; j < J; ++j) out.rotation(k, j) = quat_normalize(quat_from_rotvec(decay(ox[j], ov[j], k * dt)) * out.rotation(k, j));
      out.translation(k, 0) = out.translation(k, 0) + decay(rx, rv, k * dt);
    }
    // What is left at the target, spread over the gap (smoothstep: no kink at either end).
    const int target = seed + G;
    std::vector<Vec3> e(static_cast<std::size_t>(J));
    for (int j = 0; j < J; ++j) e[j] = quat_to_rotvec(c.rotation(target, j) * quat_conj(out.rotation(G, j)));
    const Vec3 er = c.translation(target, 0) - out.translation(G, 0);
    Clip pred(J, gap, dt);
    for (int k = 1; k <= gap; ++k) {
      const double a = static_cast<double>(k) / G, w = a * a * (3 - 2 * a);
      for (int j = 0; j < J; ++j) {
        pred.rotation(k - 1, j) = quat_normalize(quat_from_rotvec(e[j] * w) * out.rotation(k, j));
        pred.translation(k - 1, j) = out.translation(k, j);
      }
      pred.translation(k - 1, 0) = out.translation(k, 0) + er * w;
    }
    return pred;
  }

 private:
  const MotionDatabase& db_;
  std::shared_ptr<const MatchSearch> search_;
  InbetweenOptions o_;
  DatabaseRows rows_;
  std::vector<int> joints_;
  std::vector<float> raw_;
  double unit_m_;
  std::vector<char> trajectory_value_;  // per feature value: a trajectory channel's (not compared at the end)
};

// Per method and gap: the windows' scores, summed, and the NPSS series.
struct Tally {
  int windows = 0, frames = 0;
  double l2q = 0, l2p = 0;
  std::vector<double> truth, pred;  // windows x gap x (joints x 4)
};

void score(const std::vector<Quat>& gq, const std::vector<Vec3>& gp, const std::vector<Quat>& pq, const std::vector<Vec3>& pp, int J, const Stats& st,
           Tally& t) {
  const int n = static_cast<int>(gq.size()) / J;
  for (int k = 0; k < n; ++k) {
    double q2 = 0, p2 = 0;
    for (int j = 0; j < J; ++j) {
      const std::size_t i = static_cast<std::size_t>(k * J + j);
      Quat a = pq[i];
      const Quat& b = gq[i];
      if (a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0) a = Quat{-a.w, -a.x, -a.y, -a.z};
      q2 += (a.w - b.w) * (a.w - b.w) + (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
      const double d[3] = {pp[i].x - gp[i].x, pp[i].y - gp[i].y, pp[i].z - gp[i].z};
      for (int c = 0; c < 3; ++c) {
        const double e = d[c] / st.std[static_cast<std::size_t>(3 * j + c)];
        p2 += e * e;
      }
      for (const double v : {b.w, b.x, b.y, b.z}) t.truth.push_back(v);
      for (const double v : {a.w, a.x, a.y, a.z}) t.pred.push_back(v);
    }
    t.l2q += std::sqrt(q2);
    t.l2p += std::sqrt(p2);
    ++t.frames;
  }
  ++t.windows;
}

}  // namespace

double npss(std::span<const double> truth, std::span<const double> pred, int windows, int T, int D) {
  double weighted = 0, weights = 0;
  std::vector<double> pg(static_cast<std::size_t>(T)), pp(static_cast<std::size_t>(T));
  for (int b = 0; b < windows; ++b)
    for (int d = 0; d < D; ++d) {
      const auto at = [&](std::span<const double> x, int t) { return x[static_cast<std::size_t>((b * T + t) * D + d)]; };
      double sg = 0, sp = 0;
      for (int k = 0; k < T; ++k) {
        // Real part of the DFT (as numpy's np.real(np.fft.fft)), squared.
        double rg = 0, rp = 0;
        for (int t = 0; t < T; ++t) {
          const double c = std::cos(2 * kPi * k * t / T);
          rg += at(truth, t) * c;
          rp += at(pred, t) * c;
        }
        pg[k] = rg * rg;
        pp[k] = rp * rp;
        sg += pg[k];
        sp += pp[k];
      }
      double cg = 0, cp = 0, emd = 0;
      for (int k = 0; k < T; ++k) {
        cg += sg > 0 ? pg[k] / sg : 0;
        cp += sp > 0 ? pp[k] / sp : 0;
        emd += std::fabs(cp - cg);
      }
      weighted += emd * sg;
      weights += sg;
    }
  return weights > 0 ? weighted / weights : 0;
}

// Long: windows x gaps x methods in one loop, each window unified once per gap (split, the
// tallies and the unified ground truth would be passed around).
Result<std::vector<InbetweenScore>> evaluate_inbetweening(const MotionDatabase& db, std::span<const Clip> held_out, const InbetweenOptions& o) {
  if (o.gaps.empty() || o.past < 2 || o.future < 1 || o.stride < 1)
    return Error("in-betweening: gaps, 2 or more seed frames, a target and a stride are needed");
  const int max_gap = *std::max_element(o.gaps.begin(), o.gaps.end());
  const int length = o.past + max_gap + o.future, J = db.skeleton.num_joints();
  for (const Clip& c : held_out)
    if (c.num_joints() != J) return Error("in-betweening: a held-out clip is not on the database's skeleton");
  auto search = MatchSearch::build(db, {}, MatchTuning{});
  if (!search) return Error("in-betweening: " + search.error().message);
  const Stats st = position_stats(db, length, o);
  FromDatabase from(db, *search, o);
  const char* names[] = {"zero-velocity", "interpolation", "graph", "matching"};
  std::map<std::pair<int, int>, Tally> tally;  // (method, gap)
  for (const Clip& c : held_out) {
    if (c.num_frames() < length) continue;
    from.set_clip(c);
    for (int w = 0; w + length <= c.num_frames(); w += o.stride) {
      const int seed = w + o.past - 1;
      const Ground g = ground_of(c, seed);
      for (const int gap : o.gaps) {
        std::vector<Quat> gq;
        std::vector<Vec3> gp;
        unified(db.skeleton, c, seed + 1, gap, g, gq, gp);
        for (int m = 0; m < 4; ++m) {
          const Clip pred = m == 0 ? zero_velocity(c, seed, gap) : m == 1 ? interpolation(c, seed, gap) : from.predict(c, seed, gap, m == 2);
          std::vector<Quat> pq;
          std::vector<Vec3> pp;
          unified(db.skeleton, pred, 0, gap, g, pq, pp);
          score(gq, gp, pq, pp, J, st, tally[{m, gap}]);
        }
      }
    }
  }
  if (tally.empty()) return Error("in-betweening: no held-out clip is long enough for a window (" + std::to_string(length) + " frames)");
  std::vector<InbetweenScore> out;
  for (auto& [key, t] : tally) {
    InbetweenScore s;
    s.method = names[key.first];
    s.gap = key.second;
    s.windows = t.windows;
    s.l2q = t.frames ? t.l2q / t.frames : 0;
    s.l2p = t.frames ? t.l2p / t.frames : 0;
    s.npss = npss(t.truth, t.pred, t.windows, key.second, 4 * J);
    out.push_back(s);
  }
  return out;
}

}  // namespace segue
