// What readers of a motion database ask (detail/format.h).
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
#include <nlohmann/json.hpp>

#include "detail/format.h"
#include "segue/base/suggest.h"
#include "segue/match/features.h"

namespace segue {

using namespace detail;

int find_clip(const std::vector<std::string>& clips, const std::string& name) {
  auto it = std::find(clips.begin(), clips.end(), name);
  if (it == clips.end()) {
    const std::string stem = std::filesystem::path(name).stem().string();
    if (!stem.empty() && stem != name) it = std::find(clips.begin(), clips.end(), stem);
  }
  return it == clips.end() ? -1 : static_cast<int>(it - clips.begin());
}

Error unknown_clip(const std::vector<std::string>& clips, const std::string& name, const std::string& db_path) {
  const std::string hint = did_you_mean(name, clips);
  return Error("no clip named '" + name + "' in the database" + (hint.empty() ? " (its clips: " + name_list(clips) + "; segue graph lists them)" : hint),
               db_path);
}

Status detail::open_snapshot(Db& d, const std::string& db_path) {
  if (auto s = open_db(d, db_path, false); !s) return s;
  if (!d.try_exec("BEGIN")) return d.error("cannot start a read transaction");
  return Ok{};
}

namespace {

// Transitions with each cell's storage class: a crafted cell ('abc', '5x', 3.7 where a row
// belongs) was read as SQLite converts it (0, 5, 3).
constexpr const char* kTransitionRows =
    "SELECT from_row, to_row, distance, probability, typeof(from_row), typeof(to_row), typeof(distance), typeof(probability) FROM transitions";

Result<Transition> transition_row(St& q, int frames, const std::string& db_path) {
  const auto number = [](const std::string& t) { return t == "real" || t == "integer"; };
  if (q.col_text(4) != "integer" || q.col_text(5) != "integer" || !number(q.col_text(6)) || !number(q.col_text(7)))
    return Error("motion database: damaged transitions table (a row of " + q.col_text(4) + ", " + q.col_text(5) + ", " + q.col_text(6) + ", " + q.col_text(7) +
                     " where integer rows and numbers belong)",
                 db_path);
  return checked_transition(q.col_int(0), q.col_int(1), q.col_real(2), q.col_real(3), frames, db_path);
}

double meta_number(const std::map<std::string, std::string>& meta, const char* key, bool& ok) {
  const auto it = meta.find(key);
  if (it == meta.end()) return ok = false, 0.0;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != 0 || !std::isfinite(v)) ok = false;
  return v;
}

// What read_database_info returns, from an open snapshot; every value checked.
Result<DatabaseInfo> read_info(Db& d, const std::string& db_path, ClipRows* rows_out) {
  auto m = read_meta(d);
  if (!m) return m.error();
  auto& meta = *m;
  DatabaseInfo info;
  info.definition = meta["definition"];
  info.rig = meta["rig"];
  info.rig_clip = info.rig.empty() ? std::string() : meta["rig_clip"];
  info.parameters = meta["parameters"];
  bool ok = true;
  info.sigma = meta_number(meta, "sigma", ok);
  info.cap = meta_number(meta, "cap", ok);
  const double largest = meta_number(meta, "frames_in_largest", ok);
  if (!ok || info.sigma <= 0 || info.cap < 0) return Error("motion database: damaged meta table (sigma, cap or frames_in_largest)", db_path);
  {
    const auto c = nlohmann::json::parse(meta["counts"], nullptr, false);
    auto counts = counts_from_json(c);
    if (!counts) return Error("motion database: damaged build counts", db_path);
    info.counts = *counts;
  }
  DatabaseOptions built;
  if (auto s = read_stored_parameters(meta["parameters"], built); !s) return Error(s.error().message, db_path);
  info.min_probability = built.transitions.min_probability;
  info.sigma_per_pair = !built.transitions.sigma && built.transitions.sigma_rule == SigmaRule::Variation;
  info.transition_frames = built.transitions.frames;
  auto rows = read_clip_rows(d, db_path);
  if (!rows) return rows.error();
  info.clips = rows->names;
  info.clip_frames = rows->frames;
  info.clip_first_row = rows->first;
  info.frames = rows->total;
  if (largest < 0 || largest > info.frames) return Error("motion database: damaged meta table (frames_in_largest)", db_path);
  info.frames_in_largest = static_cast<int>(largest);
  {
    St q(d, "SELECT COUNT(*) FROM transitions");
    if (!q.ok() || !q.row()) return Error("motion database: no transitions table", db_path);
    info.transitions = q.col_int(0);
  }
  {
    St q(d, "SELECT COALESCE(SUM(LENGTH(data)), 0) / 12 FROM candidates");
    if (!q.ok() || !q.row()) return Error("motion database: no candidates table (rebuild it with segue build)", db_path);
    info.candidates = q.col_int(0);
  }
  if (rows_out) *rows_out = std::move(rows).value();
  return info;
}
}  // namespace

Result<DatabaseInfo> read_database_info(const std::string& db_path) {
  Db d;
  if (auto s = open_snapshot(d, db_path); !s) return s.error();
  return read_info(d, db_path, nullptr);
}

int MotionDatabase::clip_of(int row) const {
  const auto& f = info.clip_first_row;
  const auto it = std::upper_bound(f.begin(), f.end(), row);
  return static_cast<int>(it - f.begin()) - 1;
}

Result<MotionDatabase> load_database(const std::string& db_path) {
  Db d;
  if (auto s = open_snapshot(d, db_path); !s) return s.error();
  ClipRows rows;
  auto info = read_info(d, db_path, &rows);
  if (!info) return info.error();
  auto meta = read_meta(d);
  if (!meta) return meta.error();
  MotionDatabase m;
  m.info = std::move(info).value();
  auto skel = skeleton_of(*meta, db_path);
  if (!skel) return skel.error();
  m.skeleton = std::move(skel).value();
  if (m.skeleton.num_joints() < 1) return Error("motion database: the stored skeleton has no joints", db_path);
  if (auto s = read_clips(d, db_path, m.skeleton.num_joints(), rows, m.clips, m.contacts, m.component, &m.cluster); !s) return s.error();
  for (const int c : m.cluster) m.clusters = std::max(m.clusters, c + 1);
  auto tags = read_tag_rows(d, db_path, rows);
  if (!tags) return tags.error();
  m.tags = std::move(tags).value();
  {
    DatabaseOptions stored;
    if (auto s = read_stored_parameters((*meta)["parameters"], stored); !s) return Error(s.error().message, db_path);
    m.match_schema = stored.match;
    auto joints = schema_joints(m.match_schema, m.skeleton);
    const std::size_t V = static_cast<std::size_t>(m.match_schema.values());
    St f(d, "SELECT clip, data FROM match_features ORDER BY clip");
    if (f.ok() && !joints) return Error(joints.error().message, db_path);  // a stored schema names the skeleton's own joints
    if (f.ok()) {
      long long expect = 0;
      while (f.row()) {
        const auto b = f.col_blob(1);
        if (f.col_int(0) != expect || expect >= static_cast<long long>(rows.frames.size()))
          return Error("motion database: damaged match_features (clip " + std::to_string(f.col_int(0) + 1) + " where clip " + std::to_string(expect + 1) +
                           " was expected)",
                       db_path);
        const std::size_t frames = static_cast<std::size_t>(rows.frames[expect]);
        if (b.size() != frames * V * sizeof(float))
          return Error("motion database: damaged match_features row for clip " + std::to_string(f.col_int(0) + 1) + " (expected " +
                           std::to_string(frames * V * 4) + " bytes)",
                       db_path);
        const std::size_t at = m.match_features.size();
        m.match_features.resize(at + frames * V);
        std::memcpy(m.match_features.data() + at, b.data(), b.size());
        ++expect;
      }
      if (expect != static_cast<long long>(rows.frames.size()))
        return Error("motion database: match_features holds " + std::to_string(expect) + " of " + std::to_string(rows.frames.size()) + " clips", db_path);
      for (const float v : m.match_features)
        if (!std::isfinite(v)) return Error("motion database: damaged match_features (a value that is not finite)", db_path);
    } else if (joints) {
      // A file written before the table existed: the same features, computed now.
      for (const Clip& c : m.clips) clip_match_features(m.skeleton, c, m.match_schema, *joints, m.match_features);
    }  // else (its own joint names, --no-retarget): no features until `segue match-features DB --schema FILE`
  }
  St q(d, (std::string(kTransitionRows) + " ORDER BY from_row, to_row").c_str());
  if (!q.ok()) return Error("motion database: no transitions table of segue's shape (from_row, to_row, distance, probability)", db_path);
  const int n = m.info.frames;
  while (q.row()) {
    auto t = transition_row(q, n, db_path);
    if (!t) return t.error();
    m.transitions.push_back(*t);
  }
  return m;
}

Result<std::vector<TransitionChoice>> transitions_at(const std::string& db_path, const std::string& clip, int frame, double min_probability) {
  Db d;
  if (auto s = open_snapshot(d, db_path); !s) return s.error();
  auto rows = read_clip_rows(d, db_path);
  if (!rows) return rows.error();
  const int id = find_clip(rows->names, clip);
  if (id < 0) return unknown_clip(rows->names, clip, db_path);
  const long long first = rows->first[id];
  const int frames = rows->frames[id];
  if (frame < 0 || frame >= frames) return Error("clip '" + clip + "' has frames 0.." + std::to_string(frames - 1) + ", not " + std::to_string(frame), db_path);
  St q(d,
       "SELECT clips.name, frames.frame, t.probability, t.distance FROM transitions t JOIN frames ON frames.row = t.to_row JOIN clips ON clips.id = frames.clip"
       " WHERE t.from_row = ? AND t.probability >= ? ORDER BY t.probability DESC");
  if (!q.ok()) return Error("motion database: no transitions table of segue's shape (from_row, to_row, distance, probability)", db_path);
  q.integer(1, first + frame).real(2, min_probability);
  std::vector<TransitionChoice> out;
  while (q.row()) {
    if (sqlite3_column_type(q.get(), 2) != SQLITE_FLOAT && sqlite3_column_type(q.get(), 2) != SQLITE_INTEGER)
      return Error("motion database: damaged transitions table (a probability that is not a number)", db_path);
    out.push_back({q.col_text(0), static_cast<int>(q.col_int(1)), q.col_real(2), q.col_real(3)});
  }
  return out;
}

Result<std::vector<long long>> transition_matrix(const std::string& db_path) {
  Db d;
  if (auto s = open_snapshot(d, db_path); !s) return s.error();
  auto rows = read_clip_rows(d, db_path);
  if (!rows) return rows.error();
  const std::size_t C = rows->names.size();
  std::vector<long long> m(C * C, 0);
  std::vector<int> clip_of_row(static_cast<std::size_t>(rows->total));
  for (std::size_t c = 0; c < C; ++c)
    for (int f = 0; f < rows->frames[c]; ++f) clip_of_row[rows->first[c] + f] = static_cast<int>(c);
  St q(d, kTransitionRows);
  if (!q.ok()) return Error("motion database: no transitions table of segue's shape (from_row, to_row, distance, probability)", db_path);
  while (q.row()) {
    auto t = transition_row(q, rows->total, db_path);
    if (!t) return t.error();
    ++m[static_cast<std::size_t>(clip_of_row[t->from]) * C + static_cast<std::size_t>(clip_of_row[t->to])];
  }
  return m;
}
nlohmann::json counts_to_json(const PruneCounts& c) {
  return {{"pairs", c.pairs},
          {"local_minima", c.local_minima},
          {"after_contacts", c.after_contacts},
          {"after_threshold", c.after_threshold},
          {"after_trivial", c.after_trivial},
          {"after_frame_limit", c.after_frame_limit},
          {"connected", c.connected},
          {"after_dead_ends", c.after_dead_ends}};
}

Result<PruneCounts> counts_from_json(const nlohmann::json& c) {
  try {
    PruneCounts n;
    n.pairs = c.at("pairs").get<long long>();
    n.local_minima = c.at("local_minima").get<long long>();
    n.after_contacts = c.at("after_contacts").get<long long>();
    n.after_threshold = c.at("after_threshold").get<long long>();
    n.after_trivial = c.at("after_trivial").get<long long>();
    n.after_frame_limit = c.at("after_frame_limit").get<long long>();
    n.connected = c.at("connected").get<long long>();
    n.after_dead_ends = c.at("after_dead_ends").get<long long>();
    return n;
  } catch (const nlohmann::json::exception& e) {
    return Error(std::string("build counts: ") + e.what());
  }
}

nlohmann::json info_to_json(const DatabaseInfo& i) {
  const BuildTimes& t = i.times;
  const nlohmann::json parameters = i.parameters.empty() ? nlohmann::json::object() : nlohmann::json::parse(i.parameters, nullptr, false);
  return {{"clips", i.clips},
          {"clip_frames", i.clip_frames},
          {"clip_first_row", i.clip_first_row},
          {"frames", i.frames},
          {"transitions", i.transitions},
          {"candidates", i.candidates},
          {"frames_in_largest", i.frames_in_largest},
          {"sigma", i.sigma},
          {"sigma_per_pair", i.sigma_per_pair},
          {"min_probability", i.min_probability},
          {"cap", i.cap},
          {"definition", i.definition},
          {"rig", i.rig.empty() ? nlohmann::json() : nlohmann::json(i.rig_clip)},
          {"parameters", parameters.is_discarded() ? nlohmann::json::object() : parameters},
          {"counts", counts_to_json(i.counts)},
          {"times", {{"load", t.load}, {"features", t.features}, {"pairs", t.pairs}, {"prune", t.prune}, {"write", t.write}, {"total", t.total}}},
          {"scan", {{"pairs", i.work.pairs}, {"old_pairs", i.work.old_pairs}, {"stopped", i.work.stopped}, {"work", i.work.work}}},
          {"warnings", i.warnings}};
}

}  // namespace segue
