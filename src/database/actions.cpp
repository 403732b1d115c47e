#include "segue/database/actions.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "segue/database/tags.h"

namespace segue {

namespace {
int step_of(const MotionDatabase& db, const ActionOptions& o) {
  const double dt = db.clips.empty() ? 1.0 / 30 : db.clips.front().frame_time();
  return std::max(1, static_cast<int>(std::lround(o.seconds / dt / std::max(1, o.samples))));
}
std::vector<int> path_from(const MotionDatabase& db, int row, int step, int samples) {
  std::vector<int> p{db.cluster[row]};
  const int clip = db.clip_of(row);
  const int end = db.info.clip_first_row[clip] + db.info.clip_frames[clip];
  for (int k = 1; k <= samples; ++k) {
    const int r = std::min(end - 1, row + k * step);
    const int c = db.cluster[r];
    if (c != p.back()) p.push_back(c);
    if (r == end - 1) break;
  }
  return p;
}
}  // namespace

std::vector<int> cluster_path(const MotionDatabase& db, int row, const ActionOptions& o) {
  if (db.cluster.empty()) return {};
  return path_from(db, row, step_of(db, o), std::max(1, o.samples));
}

namespace {
// actions_at with the annotations' rule bytes given (frame_rules: one pass over every row, made
// once by callers that ask for many frames).
std::vector<Action> actions_with(const MotionDatabase& db, int row, const ActionOptions& o, const std::vector<std::uint8_t>& rules) {
  std::vector<Action> out;
  if (db.cluster.empty() || row < 0 || row >= db.info.frames) return out;
  const int samples = std::max(1, o.samples);
  const int step = step_of(db, o);
  const auto playable = [&](int r) { return (db.component.empty() || db.component[r] == 0) && (rules.empty() || !(rules[r] & kNeverPlay)); };
  std::map<std::vector<int>, std::size_t> index;
  const auto add = [&](int target, int landing, double p) {
    const std::vector<int> path = path_from(db, landing, step, samples);
    auto [it, fresh] = index.try_emplace(path, out.size());
    if (fresh) out.push_back({path, {}, {}});
    Action& a = out[it->second];
    a.targets.push_back(target);
    a.probability.push_back(p);
  };
  const int clip = db.clip_of(row);
  if (row + 1 < db.info.frames && db.clip_of(row + 1) == clip && !(rules.size() && (rules[static_cast<std::size_t>(row) + 1] & kNeverPlay)))
    add(kPlayOn, row + 1, 1.0);
  auto it = std::lower_bound(db.transitions.begin(), db.transitions.end(), row, [](const Transition& t, int r) { return t.from < r; });
  for (; it != db.transitions.end() && it->from == row; ++it)
    if (static_cast<double>(it->probability) >= o.min_probability && playable(it->to)) add(it->to, it->to, static_cast<double>(it->probability));
  for (Action& a : out) {
    // Best first within the action (playing on, at 1, leads its action).
    std::vector<std::size_t> order(a.targets.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return a.probability[x] > a.probability[y]; });
    Action s{a.path, {}, {}};
    for (const std::size_t k : order) s.targets.push_back(a.targets[k]), s.probability.push_back(a.probability[k]);
    a = std::move(s);
  }
  std::stable_sort(out.begin(), out.end(), [](const Action& x, const Action& y) { return x.probability.front() > y.probability.front(); });
  return out;
}
}  // namespace

std::vector<Action> actions_at(const MotionDatabase& db, int row, const ActionOptions& o) { return actions_with(db, row, o, frame_rules(db)); }

ActionCounts count_actions(const MotionDatabase& db, const ActionOptions& o) {
  ActionCounts c;
  if (db.cluster.empty()) return c;
  std::vector<int> with(static_cast<std::size_t>(db.info.frames), 0);
  for (const Transition& t : db.transitions) ++with[t.from];
  const std::vector<std::uint8_t> rules = frame_rules(db);
  double sum_o = 0, sum_a = 0;
  for (int r = 0; r < db.info.frames; ++r) {
    if (with[r] == 0 || (!db.component.empty() && db.component[r] != 0)) continue;
    const std::vector<Action> a = actions_with(db, r, o, rules);
    int n = 0;
    for (const Action& x : a) n += static_cast<int>(x.targets.size());
    sum_o += n;
    sum_a += static_cast<double>(a.size());
    c.most_options = std::max(c.most_options, n);
    c.most_actions = std::max(c.most_actions, static_cast<int>(a.size()));
    ++c.frames;
  }
  if (c.frames > 0) {
    c.options = sum_o / c.frames;
    c.actions = sum_a / c.frames;
  }
  return c;
}

}  // namespace segue
