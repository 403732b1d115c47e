#include "segue/database/database.h"
#include <thread>
#include "segue/base/memory.h"

// The pipeline: build, add and prune (detail/format.h says where the rest lives).
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <tuple>
#include <nlohmann/json.hpp>

#include "detail/format.h"
#include "segue/base/file.h"
#include "segue/clip/units.h"
#include "segue/database/tags.h"
#include "segue/graph/clusters.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"

namespace segue {

namespace fs = std::filesystem;
using namespace detail;

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

FeatureWeights weights_for(const DatabaseOptions& o, const Skeleton& skel) {
  const int joints = skel.num_joints();
  FeatureWeights w = o.weights;
  if (o.length_unit) {
    w.length_unit = *o.length_unit;
  } else {
    w.length_unit = standard_metres_per_unit(skel);
  }
  if (w.joint.empty() && o.retarget) {
    if (auto d = find_definition(o.definition))
      for (const auto& j : d->joints) w.joint.push_back(j.weight);
  }
  if (w.joint.empty()) w.joint.assign(joints, 1.0);
  w.joint.resize(joints, 0.0);
  return w;
}

FrameFeatures features_of(const Prepared& p, const FeatureWeights& w) {
  std::vector<const Clip*> ptrs;
  for (const auto& c : p.clips) ptrs.push_back(&c);
  return compute_features(p.skeleton, ptrs, w);
}

// The pipeline's input from the options (progress reported as the "pairs" stage).
TransitionBuildInput pipeline_input(const DatabaseOptions& o) {
  TransitionBuildInput in;
  in.distributed = o.distributed;
  in.full_scan = o.full_scan;
  in.bounded_scan = o.bounded_scan;
  if (o.progress) in.progress = [&o](long long d, long long t) { o.progress("pairs", d, t); };
  return in;
}

// Frame layout only (clip starts and the clips' stored variation), for pruning without features.
FrameFeatures layout_of(const Prepared& p) {
  FrameFeatures f;
  for (const auto& c : p.clips) {
    f.clip_start.push_back(f.num_frames);
    f.num_frames += c.num_frames();
  }
  f.clip_start.push_back(f.num_frames);
  f.variation = p.variation;
  return f;
}

ClusterOptions cluster_options(const DatabaseOptions& o) {
  ClusterOptions c;
  c.clusters = o.clusters;
  c.threads = o.transitions.threads;
  return c;
}

// The annotations' rule bytes per row (empty when no frame has exclude or no-enter).
std::vector<std::uint8_t> rules_for(const Prepared& p) {
  std::vector<int> first;
  int n = 0;
  for (const auto& c : p.clips) {
    first.push_back(n);
    n += c.num_frames();
  }
  return rules_of(p.tags, p.names, first, n);
}

Status refuse_foreign(const std::string& db_path) {
  std::error_code ec;
  if (!fs::exists(db_path, ec)) return Ok{};
  Db probe;
  return open_db(probe, db_path, false);
}

// Cut at the threshold the candidates must cover.
double needed_cut(const TransitionOptions& t, double sigma) { return t.prune_threshold ? distance_cut(sigma, t.min_probability) : 3.0e38; }

// The match schema's joints named as the clips' skeleton names them: a name the skeleton lacks is
// found through the joint mapping onto the definition (--no-retarget keeps the clips' own names,
// so "LeftFoot" may be "l_ankle"). Channels of the default schema whose joint is not found are
// dropped with a warning (a crab has no feet to match); a schema the user gave must resolve.
Status resolve_match_schema(DatabaseOptions& o, Prepared& p) {
  if (p.clips.empty()) return Ok{};
  const bool is_default = o.match == default_match_schema();
  std::optional<JointMap> map;
  std::optional<SkeletonDefinition> def;
  MatchSchema out;
  std::string dropped;
  for (MatchChannel c : o.match.channels) {
    if (!c.is_trajectory() && p.skeleton.find(c.joint) < 0) {
      if (!map && !def && !o.definition.empty()) {
        if (auto d = find_definition(o.definition)) {
          def = std::move(d).value();
          if (auto m = map_joints(p.skeleton, &p.clips.front(), *def)) map = std::move(m).value();
        }
      }
      const int k = def ? def->find(c.joint) : -1;
      const int source = map && k >= 0 ? map->joints[k].source : -1;
      if (source < 0) {
        if (!is_default) {
          auto e = schema_joints(MatchSchema{{c}}, p.skeleton);  // fails: the message names the closest joints
          return Error((e ? "match schema: no joint '" + c.joint + "'" : e.error().message) + (map ? ", directly or through the definition's mapping" : ""));
        }
        dropped += (dropped.empty() ? "" : ", ") + channel_label(c);
        continue;
      }
      c.joint = p.skeleton.name(source);
    }
    out.channels.push_back(std::move(c));
  }
  if (!dropped.empty())
    p.warnings.push_back("motion matching: the skeleton has no joints for " + dropped + " (no joint maps to them), so features leave them out");
  o.match = std::move(out);
  return Ok{};
}

// Writes what a build, add or prune made and reads back what the file now says.
Result<DatabaseInfo> finish(const std::string& db_path, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan,
                            float cap, const TransitionGraph& g, BuildTimes times, Clock::time_point start) {
  const auto t = Clock::now();
  if (auto s = write_all(db_path, p, w, o, scan, cap, g); !s) return s.error();
  times.write = since(t);
  auto info = read_database_info(db_path);
  if (!info) return info.error();
  times.total = since(start);
  info->times = times;
  info->work = scan.work;
  info->warnings = p.warnings;
  return info;
}
// Prunes the stored candidates again (tags or options changed) and writes everything.
Result<DatabaseInfo> reprune_and_finish(const std::string& db_path, const Stored& st, const DatabaseOptions& o, BuildTimes times, Clock::time_point start) {
  const auto t = Clock::now();
  const TransitionGraph g = prune_candidates(layout_of(st.prepared), st.scan, o.transitions, rules_for(st.prepared));
  times.prune = since(t);
  return finish(db_path, st.prepared, o.weights, o, st.scan, st.cap, g, times, start);
}
}  // namespace

// The scan keeps state per pair of clips (its best candidate, 12 bytes, per thread and merged;
// its cut, 4 bytes per thread; the pruner's allowed best, 12 bytes): a square of the clips that
// outgrows memory long before the frames do (100,000 clips failed after 29 s). Checked with the
// least number of clips the files give, before any is read.
// Between stages: a cancelled build stops before anything is written.
static Status go_on(const DatabaseOptions& o) {
  if (o.cancelled && o.cancelled()) return Error("cancelled: the database was left as it was");
  return Ok{};
}

static Status clip_pairs_fit(std::size_t clips, const DatabaseOptions& o) {
  const double threads = o.transitions.threads > 0 ? o.transitions.threads : std::max(1u, std::thread::hardware_concurrency());
  const double bytes = static_cast<double>(clips) * static_cast<double>(clips) * (24 + 16 * threads);
  if (const std::string m = memory_problem(bytes, std::to_string(clips) + " clips (state per pair of clips)"); !m.empty())
    return Error(m + "; build from fewer, longer files, or several databases");
  return Ok{};
}

Result<DatabaseInfo> build_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& given) {
  DatabaseOptions o = given;
  const auto start = Clock::now();
  BuildTimes times;
  const std::vector<std::string> files = expand(inputs);
  if (files.empty()) return Error("no motion files given");
  if (auto s = clip_pairs_fit(files.size() * (o.mirror ? 2 : 1), o); !s) return s.error();
  if (auto s = check_output_path(db_path); !s) return s.error();
  std::optional<WriterLock> lock;  // the writer (rank 0) only: other ranks never write
  if (!o.distributed || o.distributed->is_root()) {
    auto l = WriterLock::acquire(db_path, o.notice, o.lock_wait_seconds);
    if (!l) return l.error();
    lock.emplace(std::move(l).value());
  }
  if (auto s = refuse_foreign(db_path); !s) return s.error();  // before any work
  Prepared p;
  auto t = Clock::now();
  if (auto s = load_inputs(files, o, p); !s) return s.error();
  if (auto s = resolve_match_schema(o, p); !s) return s.error();
  if (auto s = go_on(o); !s) return s.error();
  times.load = since(t);
  t = Clock::now();
  const FeatureWeights w = weights_for(o, p.skeleton);
  const FrameFeatures F = features_of(p, w);
  p.variation = F.variation;
  p.cluster = cluster_poses(F, cluster_options(o)).of;
  times.features = since(t);
  t = Clock::now();
  if (auto s = go_on(o); !s) return s.error();
  TransitionBuild b = build_transitions(F, p.contacts, o.transitions, pipeline_input(o), rules_for(p));
  times.prune = b.prune_seconds;
  times.pairs = since(t) - times.prune;
  if (o.distributed && !o.distributed->is_root()) return DatabaseInfo{};
  if (auto s = go_on(o); !s) return s.error();
  return finish(db_path, p, w, o, b.scan, b.cap, b.graph, times, start);
}

Result<DatabaseInfo> add_to_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& runtime) {
  const auto start = Clock::now();
  BuildTimes times;
  const std::vector<std::string> files = expand(inputs);
  if (files.empty()) return Error("no motion files given");
  std::optional<WriterLock> lock;  // from reading what is stored to the rename: one writer at a time
  if (!runtime.distributed || runtime.distributed->is_root()) {
    auto l = WriterLock::acquire(db_path, runtime.notice, runtime.lock_wait_seconds);
    if (!l) return l.error();
    lock.emplace(std::move(l).value());
  }
  auto t = Clock::now();
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  DatabaseOptions o = st->options;
  o.transitions.threads = runtime.transitions.threads;
  o.distributed = runtime.distributed;
  o.full_scan = runtime.full_scan;
  o.bounded_scan = runtime.bounded_scan;
  o.progress = runtime.progress;
  o.cancelled = runtime.cancelled;
  Prepared& p = st->prepared;
  for (const auto& f : files) {
    const std::string abs = fs::absolute(f).string();
    if (std::find(p.paths.begin(), p.paths.end(), abs) != p.paths.end()) return Error("already in the database (rebuild to replace it)", f);
  }
  const int first_new = static_cast<int>(p.contacts.size());
  if (auto s = clip_pairs_fit(p.names.size() + files.size() * (o.mirror ? 2 : 1), o); !s) return s.error();
  if (auto s = load_inputs(files, o, p); !s) return s.error();
  if (auto s = go_on(o); !s) return s.error();
  times.load = since(t);
  t = Clock::now();
  const FeatureWeights w = o.weights;
  const FrameFeatures F = features_of(p, w);
  p.variation = F.variation;
  p.cluster = cluster_poses(F, cluster_options(o)).of;
  times.features = since(t);
  t = Clock::now();
  TransitionBuildInput in = pipeline_input(o);
  in.cap = st->cap;
  in.first_new = first_new;
  in.previous = std::move(st->scan);
  TransitionBuild b = build_transitions(F, p.contacts, o.transitions, std::move(in), rules_for(p));
  times.prune = b.prune_seconds;
  times.pairs = since(t) - times.prune;
  if (o.distributed && !o.distributed->is_root()) return DatabaseInfo{};
  if (auto s = go_on(o); !s) return s.error();
  return finish(db_path, p, w, o, b.scan, b.cap, b.graph, times, start);
}

Result<DatabaseInfo> prune_database(const std::string& db_path, double min_probability, double sigma) {
  const auto start = Clock::now();
  BuildTimes times;
  auto lock = WriterLock::acquire(db_path, nullptr, DatabaseOptions{}.lock_wait_seconds);
  if (!lock) return lock.error();
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  DatabaseOptions o = st->options;
  if (!(min_probability > 0 && min_probability <= 1)) return Error("threshold must be in (0, 1]", db_path);
  o.transitions.min_probability = min_probability;
  if (sigma > 0)
    o.transitions.sigma = sigma;
  else if (sigma == 0)
    o.transitions.sigma.reset();  // from the data, by the rule it was built with
  times.load = since(start);
  const FrameFeatures layout = layout_of(st->prepared);
  const double cut = needed_cut(o.transitions, sigma_of(layout, st->scan, o.transitions).largest());
  if (cut > static_cast<double>(st->cap) * (1 + 1e-6))
    return Error("threshold " + std::to_string(min_probability) + " needs candidates up to distance " + std::to_string(cut) +
                     ", the database keeps them up to " + std::to_string(static_cast<double>(st->cap)) + " (rebuild with a lower --keep)",
                 db_path);
  const FeatureWeights w = o.weights;
  const auto t = Clock::now();
  const TransitionGraph g = prune_candidates(layout, st->scan, o.transitions, rules_for(st->prepared));
  times.prune = since(t);
  return finish(db_path, st->prepared, w, o, st->scan, st->cap, g, times, start);
}

Result<DatabaseInfo> set_match_schema(const std::string& db_path, const MatchSchema& schema) {
  const auto start = Clock::now();
  BuildTimes times;
  auto lock = WriterLock::acquire(db_path, nullptr, DatabaseOptions{}.lock_wait_seconds);
  if (!lock) return lock.error();
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  DatabaseOptions o = st->options;
  o.match = schema;
  if (auto s = resolve_match_schema(o, st->prepared); !s) return Error(s.error().message, db_path);
  times.load = since(start);
  return reprune_and_finish(db_path, *st, o, times, start);  // the same candidates: the transitions are what they were
}

namespace {
// `range`'s tag on its clip's frames changed in `p.tags`, then cut into ranges again (adding
// merges overlapping and touching ranges; removing cuts them).
Status apply_tag(Prepared& p, const TagRange& range, bool remove, const std::string& db_path) {
  if (auto s = check_tag(range.tag); !s) return Error(s.error().message, db_path);
  const int c = find_clip(p.names, range.clip);
  if (c < 0) return unknown_clip(p.names, range.clip, db_path);
  const int frames = p.clips[c].num_frames();
  if (range.first < 0 || range.last < range.first || range.last >= frames)
    return Error("frames " + std::to_string(range.first) + ":" + std::to_string(range.last + 1) + " are not in clip '" + p.names[c] +
                     "' (frames 0:" + std::to_string(frames) + ")",
                 db_path);
  const std::string& name = p.names[c];
  std::vector<char> on(static_cast<std::size_t>(frames), 0);
  std::vector<TagRange> next;
  for (const TagRange& t : p.tags) {
    if (t.clip == name && t.tag == range.tag)
      std::fill(on.begin() + t.first, on.begin() + t.last + 1, 1);
    else
      next.push_back(t);
  }
  std::fill(on.begin() + range.first, on.begin() + range.last + 1, remove ? 0 : 1);
  for (int f = 0; f < frames;) {
    if (!on[f]) {
      ++f;
      continue;
    }
    int e = f;
    while (e + 1 < frames && on[static_cast<std::size_t>(e) + 1]) ++e;
    next.push_back({name, f, e, range.tag});
    f = e + 1;
  }
  p.tags = std::move(next);
  return Ok{};
}
}  // namespace

Result<DatabaseInfo> tag_database(const std::string& db_path, const TagRange& range, bool remove) {
  return tag_database(db_path, std::span<const TagRange>(&range, 1), remove);
}

Result<DatabaseInfo> tag_database(const std::string& db_path, std::span<const TagRange> ranges, bool remove) {
  const auto start = Clock::now();
  BuildTimes times;
  for (const TagRange& r : ranges)
    if (auto s = check_tag(r.tag); !s) return Error(s.error().message, db_path);
  auto lock = WriterLock::acquire(db_path, nullptr, DatabaseOptions{}.lock_wait_seconds);
  if (!lock) return lock.error();
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  Prepared& p = st->prepared;
  for (const TagRange& r : ranges)
    if (auto s = apply_tag(p, r, remove, db_path); !s) return s.error();
  // By clip id, as the tags table is read back.
  std::map<std::string, int> id;
  for (std::size_t k = 0; k < p.names.size(); ++k) id[p.names[k]] = static_cast<int>(k);
  std::sort(p.tags.begin(), p.tags.end(),
            [&](const TagRange& a, const TagRange& b) { return std::tie(id[a.clip], a.first, a.last, a.tag) < std::tie(id[b.clip], b.first, b.last, b.tag); });
  times.load = since(start);
  return reprune_and_finish(db_path, *st, st->options, times, start);
}

}  // namespace segue
