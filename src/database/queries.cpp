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
  return Error("no clip named '" + name + "' in the database" + (hint.empty() ? " (its clips: " + name_list(clips) + "; segue graph lists them)" : hint), db_path);
}

Result<DatabaseInfo> read_database_info(const std::string& db_path) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  auto m = read_meta(d);
  if (!m) return m.error();
  auto& meta = *m;
  DatabaseInfo info;
  info.definition = meta["definition"];
  info.parameters = meta["parameters"];
  info.sigma = std::atof(meta["sigma"].c_str());
  info.cap = std::atof(meta["cap"].c_str());
  info.frames_in_largest = std::atoi(meta["frames_in_largest"].c_str());
  try {
    const auto c = nlohmann::json::parse(meta["counts"]);
    info.counts = {c.at("pairs").get<long long>(), c.at("local_minima").get<long long>(), c.at("after_contacts").get<long long>(),
                   c.at("after_threshold").get<long long>(), c.at("after_trivial").get<long long>(), c.at("after_dead_ends").get<long long>(),
                   c.at("connected").get<long long>(), c.at("after_frame_limit").get<long long>()};
  } catch (const nlohmann::json::exception&) {
    return Error("motion database: damaged build counts", db_path);
  }
  DatabaseOptions built;
  if (auto s = read_stored_parameters(meta["parameters"], built); !s) return Error(s.error().message, db_path);
  info.min_probability = built.transitions.min_probability;
  {
    St q(d, "SELECT name, frames, first_row FROM clips ORDER BY id");
    while (q.row()) {
      info.clips.push_back(q.col_text(0));
      info.clip_frames.push_back(static_cast<int>(q.col_int(1)));
      info.clip_first_row.push_back(static_cast<int>(q.col_int(2)));
      info.frames += info.clip_frames.back();
    }
  }
  {
    St q(d, "SELECT COUNT(*) FROM transitions");
    if (q.row()) info.transitions = q.col_int(0);
  }
  {
    St q(d, "SELECT COALESCE(SUM(LENGTH(data)), 0) / 12 FROM candidates");
    if (q.row()) info.candidates = q.col_int(0);
  }
  return info;
}

int MotionDatabase::clip_of(int row) const {
  const auto& f = info.clip_first_row;
  const auto it = std::upper_bound(f.begin(), f.end(), row);
  return static_cast<int>(it - f.begin()) - 1;
}

Result<MotionDatabase> load_database(const std::string& db_path) {
  auto info = read_database_info(db_path);
  if (!info) return info.error();
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  auto meta = read_meta(d);
  if (!meta) return meta.error();
  MotionDatabase m;
  m.info = std::move(info).value();
  auto skel = skeleton_of(*meta, db_path);
  if (!skel) return skel.error();
  m.skeleton = std::move(skel).value();
  if (auto s = read_clips(d, db_path, m.skeleton.num_joints(), m.clips, nullptr, nullptr, nullptr, m.contacts, m.component); !s) return s.error();
  St q(d, "SELECT from_row, to_row, distance, probability FROM transitions ORDER BY from_row, to_row");
  const int n = m.info.frames;
  while (q.row()) {
    Transition t{static_cast<int>(q.col_int(0)), static_cast<int>(q.col_int(1)), static_cast<float>(q.col_real(2)), static_cast<float>(q.col_real(3))};
    if (t.from < 0 || t.from >= n || t.to < 0 || t.to >= n) return Error("motion database: damaged transitions table", db_path);
    m.transitions.push_back(t);
  }
  return m;
}

Result<std::vector<TransitionChoice>> transitions_at(const std::string& db_path, const std::string& clip, int frame, double min_probability) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  std::vector<std::string> names;
  for (St all(d, "SELECT name FROM clips ORDER BY id"); all.row();) names.push_back(all.col_text(0));
  const int id = find_clip(names, clip);
  if (id < 0) return unknown_clip(names, clip, db_path);
  St c(d, "SELECT first_row, frames FROM clips WHERE name = ?");
  c.text(1, names[static_cast<std::size_t>(id)]);
  if (!c.row()) return unknown_clip(names, clip, db_path);
  const long long first = c.col_int(0);
  const int frames = static_cast<int>(c.col_int(1));
  if (frame < 0 || frame >= frames) return Error("clip '" + clip + "' has frames 0.." + std::to_string(frames - 1) + ", not " + std::to_string(frame), db_path);
  St q(d,
       "SELECT clips.name, frames.frame, t.probability, t.distance FROM transitions t JOIN frames ON frames.row = t.to_row JOIN clips ON clips.id = frames.clip"
       " WHERE t.from_row = ? AND t.probability >= ? ORDER BY t.probability DESC");
  q.integer(1, first + frame).real(2, min_probability);
  std::vector<TransitionChoice> out;
  while (q.row())
    out.push_back({q.col_text(0), static_cast<int>(q.col_int(1)), q.col_real(2), q.col_real(3)});
  return out;
}


Result<std::vector<long long>> transition_matrix(const std::string& db_path) {
  auto info = read_database_info(db_path);
  if (!info) return info.error();
  const std::size_t C = info->clips.size();
  std::vector<long long> m(C * C, 0);
  std::vector<int> clip_of_row(static_cast<std::size_t>(info->frames));
  for (std::size_t c = 0; c < C; ++c)
    for (int f = 0; f < info->clip_frames[c]; ++f) clip_of_row[static_cast<std::size_t>(info->clip_first_row[c] + f)] = static_cast<int>(c);
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  St q(d, "SELECT from_row, to_row FROM transitions");
  while (q.row()) {
    const long long a = q.col_int(0), b = q.col_int(1);
    if (a < 0 || b < 0 || a >= info->frames || b >= info->frames) return Error("motion database: damaged transitions table", db_path);
    ++m[static_cast<std::size_t>(clip_of_row[static_cast<std::size_t>(a)]) * C + static_cast<std::size_t>(clip_of_row[static_cast<std::size_t>(b)])];
  }
  return m;
}
}  // namespace segue
