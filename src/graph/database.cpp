#include "segue/graph/database.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "segue/io/file.h"
#include "segue/io/load.h"
#include "segue/retarget/retarget.h"

namespace segue {

namespace fs = std::filesystem;

namespace {
constexpr const char* kKind = "segue motion database";
constexpr int kSchema = 1;

struct Db {
  sqlite3* db = nullptr;
  std::string path;
  ~Db() {
    if (db) sqlite3_close(db);
  }
  Error error(const std::string& what) const { return Error("motion database: " + what + (db ? std::string(": ") + sqlite3_errmsg(db) : ""), path); }
  bool exec(const char* sql) { return sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK; }
};

struct St {
  sqlite3_stmt* s = nullptr;
  St(Db& d, const char* sql) { sqlite3_prepare_v2(d.db, sql, -1, &s, nullptr); }
  ~St() { sqlite3_finalize(s); }
  St& t(int i, const std::string& v) { sqlite3_bind_text(s, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT); return *this; }
  St& n(int i, long long v) { sqlite3_bind_int64(s, i, v); return *this; }
  St& r(int i, double v) { sqlite3_bind_double(s, i, v); return *this; }
  St& b(int i, const void* p, int bytes) { sqlite3_bind_blob(s, i, p, bytes, SQLITE_TRANSIENT); return *this; }
  bool done() {
    const bool ok = sqlite3_step(s) == SQLITE_DONE;
    sqlite3_reset(s);
    return ok;
  }
};

Status open_db(Db& d, const std::string& path, bool write) {
  d.path = path;
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  if (!write && !existed) return Error("no motion database here", path);
  if (sqlite3_open_v2(path.c_str(), &d.db, write ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    return d.error("cannot open");
  sqlite3_busy_timeout(d.db, 5000);
  if (existed) {
    // A file that is not ours (or not SQLite at all) is refused, never overwritten.
    sqlite3_stmt* q = nullptr;
    const bool ok = sqlite3_prepare_v2(d.db, "SELECT value FROM meta WHERE key = 'kind'", -1, &q, nullptr) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW &&
                    std::strcmp(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)), kKind) == 0;
    sqlite3_finalize(q);
    if (!ok) return Error("not a segue motion database (refusing to touch it)", path);
  }
  return Ok{};
}

std::vector<std::string> expand(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& in : inputs) {
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::recursive_directory_iterator(in, ec)) {
        const auto x = e.path().extension().string();
        if (e.is_regular_file(ec) && (x == ".bvh" || x == ".amc" || x == ".BVH" || x == ".AMC")) found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else {
      out.push_back(in);
    }
  }
  return out;
}

std::string fnv_hex(const std::string& path) {
  auto f = MappedFile::open(path);
  return f ? fnv1a64_hex(f->text()) : std::string();
}
}  // namespace

Result<DatabaseInfo> build_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& o) {
  const std::vector<std::string> files = expand(inputs);
  if (files.empty()) return Error("no motion files given");
  {
    // Refuse a foreign file before any work (opening creates nothing until a table is written).
    std::error_code ec;
    if (fs::exists(db_path, ec)) {
      Db probe;
      if (auto s = open_db(probe, db_path, false); !s) return s.error();
    }
  }
  // 1. Load every clip onto one skeleton.
  std::optional<SkeletonDefinition> def;
  if (o.retarget) {
    auto d = find_definition(o.definition);
    if (!d) return d.error();
    def = std::move(d).value();
  }
  Skeleton skel;
  std::vector<Clip> clips;
  std::vector<std::string> names, hashes;
  for (const auto& f : files) {
    auto lm = load_motion(f);
    if (!lm) return lm.error();
    if (def) {
      auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, *def);
      if (!m) return Error(m.error().message, f);
      RetargetOptions ro;
      ro.measure = false;
      auto r = retarget(lm->motion.skeleton, lm->motion.clip, def->skeleton(), plan_onto_definition(*def, *m), ro);
      if (!r) return Error(r.error().message, f);
      if (clips.empty()) skel = r->skeleton;
      clips.push_back(std::move(r->clip));
    } else {
      const Skeleton& s = lm->motion.skeleton;
      if (clips.empty()) {
        skel = s;
      } else if (s.signature() != skel.signature()) {
        std::string diff;
        for (int j = 0; j < std::max(s.num_joints(), skel.num_joints()) && diff.size() < 200; ++j) {
          const std::string a = j < skel.num_joints() ? skel.name(j) : "(none)", b = j < s.num_joints() ? s.name(j) : "(none)";
          if (a != b || (j < s.num_joints() && j < skel.num_joints() && s.parent(j) != skel.parent(j))) diff += " joint " + std::to_string(j) + ": '" + a + "' vs '" + b + "';";
        }
        return Error("--no-retarget: this clip's skeleton differs from the first clip's (" + files.front() + "):" + (diff.empty() ? " end sites differ" : diff), f);
      }
      clips.push_back(std::move(lm->motion.clip));
    }
    std::string name = fs::path(f).stem().string();
    for (int k = 2; std::find(names.begin(), names.end(), name) != names.end(); ++k) name = fs::path(f).stem().string() + "_" + std::to_string(k);
    names.push_back(name);
    hashes.push_back(fnv_hex(f));
  }
  // 2. Features, contacts, transitions.
  FeatureWeights w;
  if (def) {
    w.joint.clear();
    for (const auto& j : def->joints) w.joint.push_back(j.weight);
  }
  std::vector<const Clip*> ptrs;
  for (const auto& c : clips) ptrs.push_back(&c);
  const FrameFeatures F = compute_features(skel, ptrs, w);
  std::vector<std::uint8_t> contacts;
  const int lf = skel.find(def ? "LeftFoot" : ""), rf = skel.find(def ? "RightFoot" : "");
  if (lf >= 0 && rf >= 0) {
    const double leg = length(skel.offset(skel.find("LeftLowLeg"))) + length(skel.offset(lf));
    for (const auto& c : clips) {
      const auto k = foot_contacts(skel, c, lf, rf, 0.05 * leg, 0.5 * leg);
      contacts.insert(contacts.end(), k.begin(), k.end());
    }
  }
  const TransitionGraph g = build_transitions(F, contacts, o.transitions);

  // 3. Write, in one transaction.
  Db d;
  if (auto s = open_db(d, db_path, true); !s) return s.error();
  if (!d.exec("PRAGMA journal_mode=WAL") || !d.exec("BEGIN IMMEDIATE")) return d.error("cannot start a transaction");
  const char* schema =
      "DROP TABLE IF EXISTS meta; DROP TABLE IF EXISTS clips; DROP TABLE IF EXISTS frames; DROP TABLE IF EXISTS transitions;"
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
      "CREATE TABLE clips(id INTEGER PRIMARY KEY, name TEXT UNIQUE, path TEXT, hash TEXT, first_row INTEGER, frames INTEGER, frame_time REAL);"
      "CREATE TABLE frames(row INTEGER PRIMARY KEY, clip INTEGER, frame INTEGER, contacts INTEGER, component INTEGER, pose BLOB);"
      "CREATE TABLE transitions(from_row INTEGER, to_row INTEGER, distance REAL, probability REAL, PRIMARY KEY(from_row, to_row)) WITHOUT ROWID;";
  if (!d.exec(schema)) {
    Error e = d.error("cannot create tables");
    d.exec("ROLLBACK");
    return e;
  }
  bool ok = true;
  {
    St meta(d, "INSERT INTO meta(key, value) VALUES(?, ?)");
    nlohmann::json counts = {{"pairs", g.counts.pairs}, {"local_minima", g.counts.local_minima}, {"after_contacts", g.counts.after_contacts},
                             {"after_threshold", g.counts.after_threshold}, {"after_trivial", g.counts.after_trivial}, {"after_dead_ends", g.counts.after_dead_ends}};
    nlohmann::json params = {{"min_probability", o.transitions.min_probability}, {"sigma_given", o.transitions.sigma}, {"trivial_frames", o.transitions.trivial_frames},
                             {"prune", {o.transitions.prune_contacts, o.transitions.prune_local_maxima, o.transitions.prune_threshold, o.transitions.prune_trivial, o.transitions.prune_dead_ends}},
                             {"height_weight", F.weights.height}, {"nu", F.weights.nu}, {"joint_weights", F.weights.joint}};
    BvhDocument sd = bvh_from_motion(skel, Clip(skel.num_joints(), 0, clips.front().frame_time()));
    const std::pair<std::string, std::string> kv[] = {{"kind", kKind}, {"schema_version", std::to_string(kSchema)}, {"definition", def ? def->name : ""},
                                                      {"sigma", std::to_string(g.sigma)}, {"counts", counts.dump()}, {"parameters", params.dump()},
                                                      {"frames_in_largest", std::to_string(g.frames_in_largest)}, {"skeleton", write_bvh(sd)}};
    for (const auto& [k, v] : kv) ok = ok && meta.t(1, k).t(2, v).done();
    St cl(d, "INSERT INTO clips(id, name, path, hash, first_row, frames, frame_time) VALUES(?,?,?,?,?,?,?)");
    for (std::size_t c = 0; c < clips.size(); ++c)
      ok = ok && cl.n(1, static_cast<long long>(c)).t(2, names[c]).t(3, fs::absolute(files[c]).string()).t(4, hashes[c]).n(5, F.clip_start[c]).n(6, clips[c].num_frames()).r(7, clips[c].frame_time()).done();
    St fr(d, "INSERT INTO frames(row, clip, frame, contacts, component, pose) VALUES(?,?,?,?,?,?)");
    std::vector<double> pose(static_cast<std::size_t>(skel.num_joints()) * 7);
    for (std::size_t c = 0; c < clips.size() && ok; ++c) {
      for (int f = 0; f < clips[c].num_frames() && ok; ++f) {
        for (int j = 0; j < skel.num_joints(); ++j) {
          const Quat q = clips[c].rotation(f, j);
          const Vec3 t = clips[c].translation(f, j);
          double* p = pose.data() + static_cast<std::size_t>(j) * 7;
          p[0] = q.w; p[1] = q.x; p[2] = q.y; p[3] = q.z; p[4] = t.x; p[5] = t.y; p[6] = t.z;
        }
        const int row = F.clip_start[c] + f;
        ok = fr.n(1, row).n(2, static_cast<long long>(c)).n(3, f).n(4, contacts.empty() ? 0 : contacts[static_cast<std::size_t>(row)]).n(5, g.component[static_cast<std::size_t>(row)])
                 .b(6, pose.data(), static_cast<int>(pose.size() * sizeof(double)))
                 .done();
      }
    }
    St tr(d, "INSERT INTO transitions(from_row, to_row, distance, probability) VALUES(?,?,?,?)");
    for (const Transition& t : g.transitions) {
      if (!ok) break;
      ok = tr.n(1, t.from).n(2, t.to).r(3, t.distance).r(4, t.probability).done();
    }
  }
  if (!ok || !d.exec("COMMIT")) {
    Error e = d.error("writing failed");
    d.exec("ROLLBACK");
    return e;
  }
  return read_database_info(db_path);
}

Result<DatabaseInfo> read_database_info(const std::string& db_path) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  DatabaseInfo info;
  std::map<std::string, std::string> meta;
  {
    St q(d, "SELECT key, value FROM meta");
    while (sqlite3_step(q.s) == SQLITE_ROW) meta[reinterpret_cast<const char*>(sqlite3_column_text(q.s, 0))] = reinterpret_cast<const char*>(sqlite3_column_text(q.s, 1));
  }
  if (meta["schema_version"] != std::to_string(kSchema)) return Error("motion database schema " + meta["schema_version"] + " (this segue reads " + std::to_string(kSchema) + ")", db_path);
  info.definition = meta["definition"];
  info.sigma = std::atof(meta["sigma"].c_str());
  info.frames_in_largest = std::atoi(meta["frames_in_largest"].c_str());
  try {
    const auto c = nlohmann::json::parse(meta["counts"]);
    info.counts = {c.at("pairs").get<long long>(), c.at("local_minima").get<long long>(), c.at("after_contacts").get<long long>(),
                   c.at("after_threshold").get<long long>(), c.at("after_trivial").get<long long>(), c.at("after_dead_ends").get<long long>()};
  } catch (const nlohmann::json::exception&) {
    return Error("motion database: damaged build counts", db_path);
  }
  {
    St q(d, "SELECT name, frames FROM clips ORDER BY id");
    while (sqlite3_step(q.s) == SQLITE_ROW) {
      info.clips.push_back(reinterpret_cast<const char*>(sqlite3_column_text(q.s, 0)));
      info.clip_frames.push_back(sqlite3_column_int(q.s, 1));
      info.frames += info.clip_frames.back();
    }
  }
  {
    St q(d, "SELECT COUNT(*) FROM transitions");
    if (sqlite3_step(q.s) == SQLITE_ROW) info.transitions = sqlite3_column_int64(q.s, 0);
  }
  return info;
}

Result<std::vector<TransitionChoice>> transitions_at(const std::string& db_path, const std::string& clip, int frame, double min_probability) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  St c(d, "SELECT first_row, frames FROM clips WHERE name = ?");
  c.t(1, clip);
  if (sqlite3_step(c.s) != SQLITE_ROW) return Error("no clip named '" + clip + "' in the database", db_path);
  const long long first = sqlite3_column_int64(c.s, 0);
  const int frames = sqlite3_column_int(c.s, 1);
  if (frame < 0 || frame >= frames) return Error("clip '" + clip + "' has frames 0.." + std::to_string(frames - 1) + ", not " + std::to_string(frame), db_path);
  St q(d,
       "SELECT clips.name, frames.frame, t.probability, t.distance FROM transitions t JOIN frames ON frames.row = t.to_row JOIN clips ON clips.id = frames.clip"
       " WHERE t.from_row = ? AND t.probability >= ? ORDER BY t.probability DESC");
  q.n(1, first + frame).r(2, min_probability);
  std::vector<TransitionChoice> out;
  while (sqlite3_step(q.s) == SQLITE_ROW)
    out.push_back({reinterpret_cast<const char*>(sqlite3_column_text(q.s, 0)), sqlite3_column_int(q.s, 1), sqlite3_column_double(q.s, 2), sqlite3_column_double(q.s, 3)});
  return out;
}

}  // namespace segue
