#include "segue/database/database.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>

#include "segue/base/parallel.h"
#include "segue/base/sqlite.h"
#include "segue/clip/contacts.h"
#include "segue/clip/fk.h"
#include "segue/clip/units.h"
#include "segue/io/bvh.h"
#include "segue/base/file.h"
#include "segue/io/motion.h"
#include "segue/io/load.h"
#include "segue/retarget/retarget.h"

namespace segue {

namespace fs = std::filesystem;

namespace {
constexpr const char* kKind = "segue motion database";
constexpr int kSchema = 2;

using Db = sqlite::Database;
using St = sqlite::Statement;

// "INSERT ... VALUES" followed by `rows` copies of the row's placeholders.
std::string batch_sql(const std::string& insert, const std::string& row, int rows) {
  std::string q = insert;
  for (int i = 0; i < rows; ++i) q += (i ? "," : "") + row;
  return q;
}

Status open_db(Db& d, const std::string& path, bool write) {
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  if (!write && !existed) return Error("no motion database here", path);
  if (auto s = d.open(path, write ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY, "motion database"); !s) return s;
  if (existed) {
    // A file that is not ours (or not SQLite at all) is refused, never overwritten.
    St q(d, "SELECT value FROM meta WHERE key = 'kind'");
    if (!q.ok() || !q.row() || q.col_text(0) != kKind) return Error("not a segue motion database (refusing to touch it)", path);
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

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Clips on one skeleton with everything the scan and the file need.
struct Prepared {
  Skeleton skeleton;
  std::string signature;               // of the clips' skeleton (the --no-retarget check)
  std::vector<Clip> clips;
  std::vector<std::string> names, paths, hashes;
  std::vector<std::uint8_t> contacts;  // per row
};

nlohmann::json params_json(const DatabaseOptions& o, const FeatureWeights& w) {
  const TransitionOptions& t = o.transitions;
  return {{"min_probability", t.min_probability}, {"sigma_given", t.sigma}, {"sigma_rule", t.sigma_rule == SigmaRule::ClipPairs ? "clip_pairs" : "quantile"}, {"sigma_quantile", t.sigma_quantile}, {"keep_probability", t.keep_probability}, {"connect_clips", t.connect_clips}, {"connect_factor", t.connect_factor},
          {"keep_per_frame", t.keep_per_frame}, {"max_per_frame", t.max_per_frame},
          {"window", t.window}, {"trivial_frames", t.trivial_frames},
          {"prune", {{"contacts", t.prune_contacts}, {"local_maxima", t.prune_local_maxima}, {"threshold", t.prune_threshold}, {"trivial", t.prune_trivial}, {"dead_ends", t.prune_dead_ends}}},
          {"height_weight", w.height}, {"length_unit", w.length_unit}, {"nu", w.nu}, {"joint_weights", w.joint}, {"retarget", o.retarget}, {"definition", o.definition}};
}

Status options_from_json(const std::string& text, DatabaseOptions& o) {
  try {
    const auto j = nlohmann::json::parse(text);
    TransitionOptions& t = o.transitions;
    t.min_probability = j.at("min_probability").get<double>();
    t.sigma = j.at("sigma_given").get<double>();
    t.sigma_quantile = j.at("sigma_quantile").get<double>();
    t.sigma_rule = j.at("sigma_rule").get<std::string>() == "quantile" ? SigmaRule::Quantile : SigmaRule::ClipPairs;
    t.keep_probability = j.at("keep_probability").get<double>();
    t.connect_clips = j.at("connect_clips").get<bool>();
    t.connect_factor = j.at("connect_factor").get<double>();
    t.keep_per_frame = j.at("keep_per_frame").get<int>();
    t.max_per_frame = j.at("max_per_frame").get<int>();
    t.window = j.at("window").get<int>();
    t.trivial_frames = j.at("trivial_frames").get<int>();
    const auto& p = j.at("prune");
    t.prune_contacts = p.at("contacts").get<bool>();
    t.prune_local_maxima = p.at("local_maxima").get<bool>();
    t.prune_threshold = p.at("threshold").get<bool>();
    t.prune_trivial = p.at("trivial").get<bool>();
    t.prune_dead_ends = p.at("dead_ends").get<bool>();
    o.weights.height = j.at("height_weight").get<double>();
    o.weights.length_unit = j.at("length_unit").get<double>();
    o.weights.nu = j.at("nu").get<double>();
    o.weights.joint = j.at("joint_weights").get<std::vector<double>>();
    o.retarget = j.at("retarget").get<bool>();
    o.definition = j.at("definition").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    return Error(std::string("motion database: damaged build parameters (") + e.what() + ")");
  }
  return Ok{};
}

std::vector<std::uint8_t> contacts_for(const Skeleton& skel, const Clip& c, bool canonical) {
  return foot_contacts(skel, c, skel.find(canonical ? "LeftFoot" : ""), skel.find(canonical ? "RightFoot" : ""));
}

// Loads, retargets and names `files`, appending to `p` (which may hold a database's clips).
Status load_inputs(const std::vector<std::string>& files, const DatabaseOptions& o, Prepared& p) {
  std::optional<SkeletonDefinition> def;
  if (o.retarget) {
    auto d = find_definition(o.definition);
    if (!d) return d.error();
    def = std::move(d).value();
  }
  // Files load, retarget and hash in parallel (each on its own); the results join `p` in order,
  // so names, the skeleton check and the first error are those of a sequential load.
  struct Loaded {
    std::optional<Error> error;
    Skeleton skel;
    Clip clip;
    std::vector<std::uint8_t> contacts;
    std::string hash;
  };
  std::vector<Loaded> got(files.size());
  std::atomic<long long> done{0};
  std::mutex progress_mu;
  parallel_for(0, static_cast<long long>(files.size()), 1, o.transitions.threads, [&](long long a, long long b) {  // --jobs
    for (long long i = a; i < b; ++i) {
      const std::string& f = files[static_cast<std::size_t>(i)];
      Loaded& out = got[static_cast<std::size_t>(i)];
      auto lm = load_motion(f);
      if (!lm) {
        out.error = lm.error();
      } else if (def) {
        auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, *def);
        if (!m) {
          out.error = Error(m.error().message, f);
        } else {
          RetargetOptions ro;
          ro.measure = false;
          auto r = retarget(lm->motion.skeleton, lm->motion.clip, def->skeleton(), plan_onto_definition(*def, *m), ro);
          if (!r) {
            out.error = Error(r.error().message, f);
          } else {
            out.skel = std::move(r->skeleton);
            out.clip = std::move(r->clip);
          }
        }
      } else {
        out.skel = std::move(lm->motion.skeleton);
        out.clip = std::move(lm->motion.clip);
      }
      if (!out.error) {
        out.contacts = contacts_for(out.skel, out.clip, def.has_value());
        if (auto fp = fingerprint_file(f)) out.hash = fp->hash;
      }
      const long long n = done.fetch_add(1) + 1;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(progress_mu);
        o.progress("load", n, static_cast<long long>(files.size()));
      }
    }
  });
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string& f = files[i];
    Loaded& in = got[i];
    if (in.error) return *in.error;
    if (!def && !p.signature.empty() && in.skel.signature() != p.signature) {
      std::string diff;
      const Skeleton& s0 = p.skeleton;
      const Skeleton& skel = in.skel;
      for (int j = 0; j < std::max(skel.num_joints(), s0.num_joints()) && diff.size() < 200; ++j) {
        const std::string a = j < s0.num_joints() ? s0.name(j) : "(none)", b = j < skel.num_joints() ? skel.name(j) : "(none)";
        if (a != b || (j < skel.num_joints() && j < s0.num_joints() && skel.parent(j) != s0.parent(j))) diff += " joint " + std::to_string(j) + ": '" + a + "' vs '" + b + "';";
      }
      return Error("--no-retarget: this clip's skeleton differs from the database's first clip (" + (p.paths.empty() ? std::string("?") : p.paths.front()) +
                       "):" + (diff.empty() ? " offsets or end sites differ" : diff),
                   f);
    }
    if (p.signature.empty()) {
      p.signature = in.skel.signature();
      p.skeleton = in.skel;
    }
    const std::string stem = fs::path(f).stem().string();
    std::string name = stem;
    for (int k = 2; std::find(p.names.begin(), p.names.end(), name) != p.names.end(); ++k) name = stem + "_" + std::to_string(k);
    p.contacts.insert(p.contacts.end(), in.contacts.begin(), in.contacts.end());
    p.clips.push_back(std::move(in.clip));
    p.names.push_back(name);
    p.paths.push_back(fs::absolute(f).string());
    p.hashes.push_back(std::move(in.hash));
  }
  return Ok{};
}

FeatureWeights weights_for(const DatabaseOptions& o, const Skeleton& skel) {
  const int joints = skel.num_joints();
  FeatureWeights w = o.weights;
  if (o.length_unit > 0) {
    w.length_unit = o.length_unit;
  } else {
    w.length_unit = standard_metres_per_unit(skel);
  }
  if (w.joint.empty() && o.retarget) {
    if (auto d = find_definition(o.definition))
      for (const auto& j : d->joints) w.joint.push_back(j.weight);
  }
  if (w.joint.empty()) w.joint.assign(static_cast<std::size_t>(joints), 1.0);
  w.joint.resize(static_cast<std::size_t>(joints), 0.0);
  return w;
}

FrameFeatures features_of(const Prepared& p, const FeatureWeights& w) {
  std::vector<const Clip*> ptrs;
  for (const auto& c : p.clips) ptrs.push_back(&c);
  return compute_features(p.skeleton, ptrs, w);
}

// The scan of pairs involving rows >= first_new, in this process or spread out.
CandidateScan scan_pairs(const FrameFeatures& F, const std::vector<std::uint8_t>& contacts, const DatabaseOptions& o, float cap, int first_new) {
  ScanOptions so;
  so.window = o.transitions.window;
  so.prune_contacts = o.transitions.prune_contacts;
  so.prune_local_maxima = o.transitions.prune_local_maxima;
  so.cap = cap;
  so.keep_per_frame = o.transitions.keep_per_frame;
  so.threads = o.transitions.threads;
  if (o.progress) so.progress = [&o](long long d, long long t) { o.progress("pairs", d, t); };
  const PairScan scan(F, contacts, so);
  CandidateScan s = o.distributed ? o.distributed->scan(scan, first_new) : scan.run_all(first_new);
  s.limit_per_frame(o.transitions.keep_per_frame);  // parts from several processes meet here
  return s;
}

template <typename T>
void put_le(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the file format is little endian, like every machine we build for
  out.append(b, sizeof(T));
}

// Writes the whole database to a temporary file beside db_path (no journal: nobody else sees it)
// and renames it over db_path, so a reader or a crash sees the old database or the new one, never
// a mix; also for add and prune, which rewrite everything.
Status write_all(const std::string& db_path, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan, float cap,
                 const TransitionGraph& g) {
  const std::string tmp = db_path + ".tmp-" + std::to_string(::getpid());
  for (const char* ext : {"", "-journal", "-wal", "-shm"}) ::unlink((tmp + ext).c_str());
  Db d;
  if (auto s = open_db(d, tmp, true); !s) return s.error();
  // 64 KiB pages: a third less time to commit and sync than 4 KiB ones for the ~30 MB of a
  // Bandai-sized database (poses are 1.3 KB each, candidate blobs ~100 KB).
  if (!d.try_exec("PRAGMA page_size=65536") || !d.try_exec("PRAGMA journal_mode=OFF") || !d.try_exec("PRAGMA synchronous=OFF") || !d.try_exec("PRAGMA cache_size=-131072") ||
      !d.try_exec("BEGIN"))
    return d.error("cannot start a transaction");
  const char* schema =
      "DROP TABLE IF EXISTS meta; DROP TABLE IF EXISTS clips; DROP TABLE IF EXISTS frames; DROP TABLE IF EXISTS transitions;"
      "DROP TABLE IF EXISTS candidates; DROP TABLE IF EXISTS blobs;"
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
      "CREATE TABLE clips(id INTEGER PRIMARY KEY, name TEXT UNIQUE, path TEXT, hash TEXT, first_row INTEGER, frames INTEGER, frame_time REAL);"
      "CREATE TABLE frames(row INTEGER PRIMARY KEY, clip INTEGER, frame INTEGER, contacts INTEGER, component INTEGER, pose BLOB);"
      "CREATE TABLE transitions(from_row INTEGER, to_row INTEGER, distance REAL, probability REAL, PRIMARY KEY(from_row, to_row)) WITHOUT ROWID;"
      "CREATE TABLE candidates(clip INTEGER PRIMARY KEY, data BLOB);"
      "CREATE TABLE blobs(name TEXT PRIMARY KEY, data BLOB);";
  if (!d.try_exec(schema)) {
    Error e = d.error("cannot create tables");
    d.try_exec("ROLLBACK");
    return e;
  }
  bool ok = true;
  std::vector<int> first(p.clips.size() + 1, 0);
  for (std::size_t c = 0; c < p.clips.size(); ++c) first[c + 1] = first[c] + p.clips[c].num_frames();
  {
    St meta(d, "INSERT INTO meta(key, value) VALUES(?, ?)");
    const nlohmann::json counts = {{"pairs", g.counts.pairs}, {"local_minima", g.counts.local_minima}, {"after_contacts", g.counts.after_contacts},
                                   {"after_threshold", g.counts.after_threshold}, {"after_trivial", g.counts.after_trivial}, {"after_dead_ends", g.counts.after_dead_ends},
                                   {"connected", g.counts.connected}, {"after_frame_limit", g.counts.after_frame_limit}};
    const BvhDocument sd = bvh_from_motion(p.skeleton, Clip(p.skeleton.num_joints(), 0, p.clips.front().frame_time()));
    char cap_text[64], sigma_text[64];
    std::snprintf(cap_text, sizeof cap_text, "%.9g", static_cast<double>(cap));
    std::snprintf(sigma_text, sizeof sigma_text, "%.17g", g.sigma);
    const std::pair<std::string, std::string> kv[] = {{"kind", kKind},
                                                      {"schema_version", std::to_string(kSchema)},
                                                      {"definition", o.retarget ? o.definition : ""},
                                                      {"sigma", sigma_text},
                                                      {"cap", cap_text},
                                                      {"counts", counts.dump()},
                                                      {"parameters", params_json(o, w).dump()},
                                                      {"frames_in_largest", std::to_string(g.frames_in_largest)},
                                                      {"signature", p.signature},
                                                      {"skeleton", write_bvh(sd)}};
    for (const auto& [k, v] : kv) ok = ok && meta.text(1, k).text(2, v).done();
    St cl(d, "INSERT INTO clips(id, name, path, hash, first_row, frames, frame_time) VALUES(?,?,?,?,?,?,?)");
    for (std::size_t c = 0; c < p.clips.size(); ++c)
      ok = ok && cl.integer(1, static_cast<long long>(c)).text(2, p.names[c]).text(3, p.paths[c]).text(4, p.hashes[c]).integer(5, first[c]).integer(6, p.clips[c].num_frames()).real(7, p.clips[c].frame_time()).done();
    // Frames and transitions go in batches of rows per statement: one sqlite3_step per batch
    // halves the cost of 185k transition rows (Bandai); the last, partial batch has its own
    // statement.
    const int J = p.skeleton.num_joints();
    const std::size_t pose_values = static_cast<std::size_t>(J) * 7;
    constexpr int kFrameBatch = 32, kTransitionBatch = 64;
    std::vector<double> poses(pose_values * kFrameBatch);
    struct Row {
      int clip, frame, row;
    };
    std::vector<Row> rows;
    rows.reserve(static_cast<std::size_t>(first.back()));
    for (std::size_t c = 0; c < p.clips.size(); ++c)
      for (int f = 0; f < p.clips[c].num_frames(); ++f) rows.push_back({static_cast<int>(c), f, first[c] + f});
    const std::string frame_sql = "INSERT INTO frames(row, clip, frame, contacts, component, pose) VALUES", frame_values = "(?,?,?,?,?,?)";
    St fr_batch(d, batch_sql(frame_sql, frame_values, kFrameBatch).c_str()), fr_one(d, batch_sql(frame_sql, frame_values, 1).c_str());
    for (std::size_t k = 0; k < rows.size() && ok;) {
      const bool full = k + kFrameBatch <= rows.size();
      St& st = full ? fr_batch : fr_one;
      const int m = full ? kFrameBatch : 1;
      for (int i = 0; i < m; ++i) {
        const Row& fr_row = rows[k + static_cast<std::size_t>(i)];
        const Clip& clip = p.clips[static_cast<std::size_t>(fr_row.clip)];
        double* x = poses.data() + static_cast<std::size_t>(i) * pose_values;
        for (int j = 0; j < J; ++j, x += 7) {
          const Quat q = clip.rotation(fr_row.frame, j);
          const Vec3 t = clip.translation(fr_row.frame, j);
          x[0] = q.w; x[1] = q.x; x[2] = q.y; x[3] = q.z; x[4] = t.x; x[5] = t.y; x[6] = t.z;
        }
        const int b = 6 * i;
        st.integer(b + 1, fr_row.row).integer(b + 2, fr_row.clip).integer(b + 3, fr_row.frame).integer(b + 4, p.contacts[static_cast<std::size_t>(fr_row.row)]).integer(b + 5, g.component[static_cast<std::size_t>(fr_row.row)]);
        sqlite3_bind_blob(st.get(), b + 6, poses.data() + static_cast<std::size_t>(i) * pose_values, static_cast<int>(pose_values * sizeof(double)), SQLITE_STATIC);
      }
      ok = st.done();
      k += static_cast<std::size_t>(m);
    }
    const std::string tr_sql = "INSERT INTO transitions(from_row, to_row, distance, probability) VALUES", tr_values = "(?,?,?,?)";
    St tr_batch(d, batch_sql(tr_sql, tr_values, kTransitionBatch).c_str()), tr_one(d, batch_sql(tr_sql, tr_values, 1).c_str());
    for (std::size_t k = 0; k < g.transitions.size() && ok;) {
      const bool full = k + kTransitionBatch <= g.transitions.size();
      St& st = full ? tr_batch : tr_one;
      const int m = full ? kTransitionBatch : 1;
      for (int i = 0; i < m; ++i) {
        const Transition& t = g.transitions[k + static_cast<std::size_t>(i)];
        st.integer(4 * i + 1, t.from).integer(4 * i + 2, t.to).real(4 * i + 3, static_cast<double>(t.distance)).real(4 * i + 4, static_cast<double>(t.probability));
      }
      ok = st.done();
      k += static_cast<std::size_t>(m);
    }
    St ca(d, "INSERT INTO candidates(clip, data) VALUES(?, ?)");
    std::string blob;
    std::size_t k = 0;
    for (std::size_t c = 0; c < p.clips.size() && ok; ++c) {
      blob.clear();
      for (; k < scan.candidates.size() && scan.candidates[k].from < first[c + 1]; ++k) {
        put_le(blob, static_cast<std::int32_t>(scan.candidates[k].from));
        put_le(blob, static_cast<std::int32_t>(scan.candidates[k].to));
        put_le(blob, scan.candidates[k].distance);
      }
      ok = ca.integer(1, static_cast<long long>(c)).blob(2, blob.data(), static_cast<int>(blob.size())).done();
    }
    const auto sparse = scan.histogram.to_sparse();
    St bl(d, "INSERT INTO blobs(name, data) VALUES(?, ?)");
    ok = ok && bl.text(1, "histogram").blob(2, sparse.data(), static_cast<int>(sparse.size() * sizeof(std::uint64_t))).done();
    std::string pb;
    for (const Candidate& c : scan.pair_best) {
      put_le(pb, static_cast<std::int32_t>(c.from));
      put_le(pb, static_cast<std::int32_t>(c.to));
      put_le(pb, c.distance);
    }
    ok = ok && bl.text(1, "pair_best").blob(2, pb.data(), static_cast<int>(pb.size())).done();
    const nlohmann::json scan_counts = {{"pairs", scan.pairs}, {"local_minima", scan.local_minima}, {"after_contacts", scan.after_contacts}};
    ok = ok && meta.text(1, "scan_counts").text(2, scan_counts.dump()).done();
  }
  if (!ok || !d.try_exec("COMMIT") || !d.try_exec("PRAGMA journal_mode=WAL")) {
    Error e = d.error("writing failed");
    d.try_exec("ROLLBACK");
    d.close();
    ::unlink(tmp.c_str());
    return e;
  }
  d.close();
  if (const int fd = ::open(tmp.c_str(), O_RDONLY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  // A write-ahead log left by the old database (a killed writer, or one still open) would be
  // replayed onto the new file: fold it into the old file first.
  std::error_code ec;
  if (fs::exists(db_path + "-wal", ec)) {
    Db old;
    if (open_db(old, db_path, true)) old.try_exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  if (::rename(tmp.c_str(), db_path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return Error(std::string("motion database: cannot replace the file: ") + std::strerror(errno), db_path);
  }
  ::unlink((db_path + "-wal").c_str());
  ::unlink((db_path + "-shm").c_str());
  return Ok{};
}

// A database's clips, candidates and parameters, as loaded for add and prune.
struct Stored {
  DatabaseOptions options;
  Prepared prepared;
  CandidateScan scan;
  float cap = 0;
};

Result<std::map<std::string, std::string>> read_meta(Db& d) {
  std::map<std::string, std::string> meta;
  St q(d, "SELECT key, value FROM meta");
  if (!q.ok()) return d.error("cannot read");
  while (q.row()) meta[q.col_text(0)] = q.col_text(1);
  if (meta["schema_version"] != std::to_string(kSchema))
    return Error("motion database schema " + meta["schema_version"] + " (this segue reads " + std::to_string(kSchema) + "; rebuild it with segue build)", d.path());
  return meta;
}

Result<Skeleton> skeleton_of(const std::map<std::string, std::string>& meta, const std::string& path) {
  const auto it = meta.find("skeleton");
  if (it == meta.end()) return Error("motion database: no skeleton", path);
  auto doc = parse_bvh(it->second, path + " (stored skeleton)");
  if (!doc) return doc.error();
  auto m = motion_from_bvh(*doc, OffsetMode::Replace);
  if (!m) return m.error();
  return std::move(m->skeleton);
}

// Clips (poses), contacts and components from the frames table.
Status read_clips(Db& d, const std::string& path, int joints, std::vector<Clip>& clips, std::vector<std::string>* names, std::vector<std::string>* paths,
                  std::vector<std::string>* hashes, std::vector<std::uint8_t>& contacts, std::vector<int>& component) {
  St c(d, "SELECT name, path, hash, first_row, frames, frame_time FROM clips ORDER BY id");
  std::vector<int> first;
  while (c.row()) {
    if (names) names->push_back(c.col_text(0));
    if (paths) paths->push_back(c.col_text(1));
    if (hashes) hashes->push_back(c.col_text(2));
    first.push_back(static_cast<int>(c.col_int(3)));
    clips.emplace_back(joints, static_cast<int>(c.col_int(4)), c.col_real(5));
  }
  int total = 0;
  for (const auto& k : clips) total += k.num_frames();
  contacts.assign(static_cast<std::size_t>(total), 0);
  component.assign(static_cast<std::size_t>(total), -1);
  St f(d, "SELECT row, clip, frame, contacts, component, pose FROM frames ORDER BY row");
  int seen = 0;
  const std::size_t bytes = static_cast<std::size_t>(joints) * 7 * sizeof(double);
  while (f.row()) {
    const int row = static_cast<int>(f.col_int(0)), ci = static_cast<int>(f.col_int(1)), fr = static_cast<int>(f.col_int(2));
    if (ci < 0 || static_cast<std::size_t>(ci) >= clips.size() || fr < 0 || fr >= clips[static_cast<std::size_t>(ci)].num_frames() || row != first[static_cast<std::size_t>(ci)] + fr ||
        f.col_blob(5).size() != bytes)
      return Error("motion database: damaged frames table (row " + std::to_string(row) + ")", path);
    contacts[static_cast<std::size_t>(row)] = static_cast<std::uint8_t>(static_cast<int>(f.col_int(3)));
    component[static_cast<std::size_t>(row)] = static_cast<int>(f.col_int(4));
    std::vector<double> x(static_cast<std::size_t>(joints) * 7);
    std::memcpy(x.data(), f.col_blob(5).data(), bytes);
    Clip& clip = clips[static_cast<std::size_t>(ci)];
    for (int j = 0; j < joints; ++j) {
      const double* v = x.data() + static_cast<std::size_t>(j) * 7;
      clip.rotation(fr, j) = Quat{v[0], v[1], v[2], v[3]};
      clip.translation(fr, j) = Vec3{v[4], v[5], v[6]};
    }
    ++seen;
  }
  if (seen != total) return Error("motion database: damaged frames table (" + std::to_string(seen) + " frames for " + std::to_string(total) + ")", path);
  return Ok{};
}

Result<Stored> read_stored(const std::string& db_path, bool with_clips) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  auto meta = read_meta(d);
  if (!meta) return meta.error();
  Stored st;
  if (auto s = options_from_json((*meta)["parameters"], st.options); !s) return Error(s.error().message, db_path);
  st.cap = static_cast<float>(std::atof((*meta)["cap"].c_str()));
  auto skel = skeleton_of(*meta, db_path);
  if (!skel) return skel.error();
  Prepared& p = st.prepared;
  p.skeleton = std::move(skel).value();
  p.signature = (*meta)["signature"];
  std::vector<int> component;
  if (with_clips) {
    if (auto s = read_clips(d, db_path, p.skeleton.num_joints(), p.clips, &p.names, &p.paths, &p.hashes, p.contacts, component); !s) return s.error();
  } else {
    St c(d, "SELECT name, frames, frame_time FROM clips ORDER BY id");
    while (c.row()) {
      p.names.push_back(c.col_text(0));
      p.clips.emplace_back(0, static_cast<int>(c.col_int(1)), c.col_real(2));  // frame counts only
    }
  }
  {
    St q(d, "SELECT data FROM candidates ORDER BY clip");
    while (q.row()) {
      const auto* b = q.col_blob(0).data();
      const std::size_t n = q.col_blob(0).size() / 12;
      for (std::size_t i = 0; i < n; ++i) {
        Candidate c;
        std::int32_t from, to;
        std::memcpy(&from, b + i * 12, 4);
        std::memcpy(&to, b + i * 12 + 4, 4);
        std::memcpy(&c.distance, b + i * 12 + 8, 4);
        c.from = from;
        c.to = to;
        st.scan.candidates.push_back(c);
      }
    }
  }
  {
    St q(d, "SELECT data FROM blobs WHERE name = 'histogram'");
    if (q.row()) {
      std::vector<std::uint64_t> sparse(q.col_blob(0).size() / sizeof(std::uint64_t));
      if (!sparse.empty()) std::memcpy(sparse.data(), q.col_blob(0).data(), sparse.size() * sizeof(std::uint64_t));
      st.scan.histogram = DistanceHistogram::from_sparse(sparse);
    }
  }
  {
    const auto C = p.clips.size();
    St q(d, "SELECT data FROM blobs WHERE name = 'pair_best'");
    if (!q.row() || q.col_blob(0).size() != C * C * 12)
      return Error("motion database: damaged clip-pair bests", db_path);
    st.scan.clips = static_cast<int>(C);
    st.scan.pair_best.resize(C * C);
    const auto* b = q.col_blob(0).data();
    for (std::size_t i = 0; i < C * C; ++i) {
      std::int32_t from, to;
      std::memcpy(&from, b + i * 12, 4);
      std::memcpy(&to, b + i * 12 + 4, 4);
      std::memcpy(&st.scan.pair_best[i].distance, b + i * 12 + 8, 4);
      st.scan.pair_best[i].from = from;
      st.scan.pair_best[i].to = to;
    }
  }
  try {
    const auto c = nlohmann::json::parse((*meta)["scan_counts"]);
    st.scan.pairs = c.at("pairs").get<long long>();
    st.scan.local_minima = c.at("local_minima").get<long long>();
    st.scan.after_contacts = c.at("after_contacts").get<long long>();
  } catch (const nlohmann::json::exception&) {
    return Error("motion database: damaged scan counts", db_path);
  }
  int n = 0;
  for (const auto& c : p.clips) n += c.num_frames();
  for (const Candidate& c : st.scan.candidates)
    if (c.from < 0 || c.from >= n || c.to < 0 || c.to >= n) return Error("motion database: damaged candidates", db_path);
  return st;
}

// Frame layout only (clip starts), for pruning without features.
FrameFeatures layout_of(const std::vector<Clip>& clips) {
  FrameFeatures f;
  for (const auto& c : clips) {
    f.clip_start.push_back(f.num_frames);
    f.num_frames += c.num_frames();
  }
  f.clip_start.push_back(f.num_frames);
  return f;
}

Status refuse_foreign(const std::string& db_path) {
  std::error_code ec;
  if (!fs::exists(db_path, ec)) return Ok{};
  Db probe;
  return open_db(probe, db_path, false);
}

// Cut at the threshold the candidates must cover.
double needed_cut(const TransitionOptions& t, double sigma) {
  if (!t.prune_threshold) return 3.0e38;
  return -sigma * std::log(t.min_probability);
}

Result<DatabaseInfo> finish(const std::string& db_path, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan, float cap,
                            BuildTimes times, Clock::time_point start) {
  auto t = Clock::now();
  const TransitionGraph g = prune_candidates(layout_of(p.clips), scan, o.transitions);
  times.prune = since(t);
  t = Clock::now();
  if (auto s = write_all(db_path, p, w, o, scan, cap, g); !s) return s.error();
  times.write = since(t);
  auto info = read_database_info(db_path);
  if (!info) return info.error();
  times.total = since(start);
  info->times = times;
  return info;
}
}  // namespace

Result<DatabaseInfo> build_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& o) {
  const auto start = Clock::now();
  BuildTimes times;
  const std::vector<std::string> files = expand(inputs);
  if (files.empty()) return Error("no motion files given");
  if (auto s = refuse_foreign(db_path); !s) return s.error();  // before any work
  Prepared p;
  auto t = Clock::now();
  if (auto s = load_inputs(files, o, p); !s) return s.error();
  times.load = since(t);
  t = Clock::now();
  const FeatureWeights w = weights_for(o, p.skeleton);
  const FrameFeatures F = features_of(p, w);
  times.features = since(t);
  t = Clock::now();
  const bool root = !o.distributed || o.distributed->is_root();
  float cap = root ? candidate_cap(F, p.contacts, o.transitions) : 0.0f;
  if (o.distributed) cap = o.distributed->share(cap);
  CandidateScan scan = scan_pairs(F, p.contacts, o, cap, 0);
  // The cap came from an estimate of sigma: if the data's sigma needs more, scan again.
  float again = root && candidate_floor_cut(scan, o.transitions) > cap ? candidate_floor_cut(scan, o.transitions) * 1.25f : 0.0f;
  if (o.distributed) again = o.distributed->share(again);
  if (again > 0) {
    cap = again;
    scan = scan_pairs(F, p.contacts, o, cap, 0);
  }
  times.pairs = since(t);
  if (o.distributed && !o.distributed->is_root()) return DatabaseInfo{};
  return finish(db_path, p, w, o, scan, cap, times, start);
}

Result<DatabaseInfo> add_to_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& runtime) {
  const auto start = Clock::now();
  BuildTimes times;
  const std::vector<std::string> files = expand(inputs);
  if (files.empty()) return Error("no motion files given");
  auto t = Clock::now();
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  DatabaseOptions o = st->options;
  o.transitions.threads = runtime.transitions.threads;
  o.distributed = runtime.distributed;
  o.progress = runtime.progress;
  Prepared& p = st->prepared;
  for (const auto& f : files) {
    const std::string abs = fs::absolute(f).string();
    if (std::find(p.paths.begin(), p.paths.end(), abs) != p.paths.end()) return Error("already in the database (rebuild to replace it)", f);
  }
  const int first_new = static_cast<int>(p.contacts.size());
  if (auto s = load_inputs(files, o, p); !s) return s.error();
  times.load = since(t);
  t = Clock::now();
  const FeatureWeights w = o.weights;
  const FrameFeatures F = features_of(p, w);
  times.features = since(t);
  t = Clock::now();
  float cap = st->cap;
  CandidateScan scan = scan_pairs(F, p.contacts, o, cap, first_new);
  const bool root = !o.distributed || o.distributed->is_root();
  float again = 0;
  if (root) {
    st->scan.grow(scan.clips);
    scan.merge(std::move(st->scan));
    scan.limit_per_frame(o.transitions.keep_per_frame);  // old frames' best among old and new columns
    // sigma grew past what the stored candidates cover: scan everything with a new cap.
    if (const float need = candidate_floor_cut(scan, o.transitions); need > cap) again = need * 1.25f;
  }
  if (o.distributed) again = o.distributed->share(again);
  if (again > 0) {
    cap = again;
    scan = scan_pairs(F, p.contacts, o, cap, 0);
  }
  if (!root) return DatabaseInfo{};
  times.pairs = since(t);
  return finish(db_path, p, w, o, scan, cap, times, start);
}

Result<DatabaseInfo> prune_database(const std::string& db_path, double min_probability, double sigma) {
  const auto start = Clock::now();
  BuildTimes times;
  auto st = read_stored(db_path, true);
  if (!st) return st.error();
  DatabaseOptions o = st->options;
  if (!(min_probability > 0 && min_probability <= 1)) return Error("threshold must be in (0, 1]", db_path);
  o.transitions.min_probability = min_probability;
  if (sigma >= 0) o.transitions.sigma = sigma;
  times.load = since(start);
  const double cut = needed_cut(o.transitions, sigma_of(st->scan, o.transitions));
  if (cut > static_cast<double>(st->cap) * (1 + 1e-6))
    return Error("threshold " + std::to_string(min_probability) + " needs candidates up to distance " + std::to_string(cut) + ", the database keeps them up to " +
                     std::to_string(static_cast<double>(st->cap)) + " (rebuild with a lower --keep)",
                 db_path);
  const FeatureWeights w = o.weights;
  return finish(db_path, st->prepared, w, o, st->scan, st->cap, times, start);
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
    info.min_probability = nlohmann::json::parse(meta["parameters"]).at("min_probability").get<double>();
  } catch (const nlohmann::json::exception&) {
    return Error("motion database: damaged build counts", db_path);
  }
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
  St c(d, "SELECT first_row, frames FROM clips WHERE name = ?");
  c.text(1, clip);
  if (!c.row()) return Error("no clip named '" + clip + "' in the database", db_path);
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

}  // namespace segue

namespace segue {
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
