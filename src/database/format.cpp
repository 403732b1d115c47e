// The motion database file (detail/format.h; the schema is in segue/database/database.h).
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>

#include "detail/format.h"
#include "segue/base/assert.h"
#include "segue/base/file.h"
#include "segue/base/suggest.h"
#include "segue/database/tags.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/match/features.h"

namespace segue::detail {
namespace fs = std::filesystem;

namespace {
// "INSERT ... VALUES" followed by `rows` copies of the row's placeholders.
std::string batch_sql(const std::string& insert, const std::string& row, int rows) {
  std::string q = insert;
  for (int i = 0; i < rows; ++i) q += (i ? "," : "") + row;
  return q;
}

template <typename T>
void put_le(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the file format is little endian, like every machine we build for
  out.append(b, sizeof(T));
}

}  // namespace

Status open_db(Db& d, const std::string& path, bool write) {
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  if (!write && !existed) return Error("no motion database here", path);
  if (auto s = d.open(path, write ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY, "motion database"); !s) return s;
  if (existed) {
    // A file shorter than its header says (an interrupted copy or download) is damage, not some
    // other SQLite file: say so before any table is looked for.
    if (const long long want = sqlite::header_size(path), have = static_cast<long long>(fs::file_size(path, ec)); !ec && want > 0 && have < want)
      return Error("damaged motion database: the file is cut short (" + std::to_string(have) + " of " + std::to_string(want) +
                       " bytes; an interrupted copy or download?): copy it again or rebuild it with segue build",
                   path);
    if (auto s = d.require_tables({"meta", "clips", "frames", "transitions", "candidates", "blobs", "tags", "match_features"}); !s) return s;
    // A file that is not ours (or not SQLite at all) is refused, never overwritten.
    St q(d, "SELECT value FROM meta WHERE key = 'kind'");
    if (!q.ok() || !q.row() || q.col_text(0) != kKind) {
      const std::string what = sqlite::describe_file(path);
      return Error("not a segue motion database" + (what.empty() ? std::string() : ": it is " + what) +
                       (what == "a segue archive catalog"                   ? " (segue archive list --catalog reads it)"
                            : what.find("motion file") != std::string::npos ? " (segue build DB FILES makes a database of motion files)"
                                                                            : "") +
                       (write ? "; refusing to touch it" : ""),
                   path);
    }
  }
  return Ok{};
}

nlohmann::json stored_parameters(const DatabaseOptions& o, const FeatureWeights& w) {
  DatabaseOptions resolved = o;
  resolved.weights = w;
  resolved.length_unit = w.length_unit;
  return options_to_json(resolved);
}

Status read_stored_parameters(const std::string& text, DatabaseOptions& o) {
  const std::string source = "motion database: stored build parameters";
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (auto s = options_from_json(j, o, source); !s) return s;
    // Stored weights are the ones the build resolved: add and prune use them as they are.
    if (o.length_unit) o.weights.length_unit = *o.length_unit;
  } catch (const nlohmann::json::exception& e) {
    return Error(source + ": " + e.what());
  }
  if (auto s = o.validate(); !s) return Error(source + ": " + s.error().message);
  return Ok{};
}

// ---- writing: one function per table, then write_all -------------------------------------------
namespace {
// meta: kind, version, definition, sigma, cap, counts, parameters, the skeleton, scan counts.
bool write_meta(Db& d, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan, float cap, const TransitionGraph& g) {
  bool ok = true;
  St meta(d, "INSERT INTO meta(key, value) VALUES(?, ?)");
  const nlohmann::json counts = counts_to_json(g.counts);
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
                                                    {"parameters", stored_parameters(o, w).dump()},
                                                    {"frames_in_largest", std::to_string(g.frames_in_largest)},
                                                    {"signature", p.signature},
                                                    {"skeleton", write_bvh(sd)},
                                                    {"rig_family", p.rig_family},
                                                    {"rig", p.rig},
                                                    {"rig_clip", p.rig_clip}};
  for (const auto& [k, v] : kv) ok = ok && meta.text(1, k).text(2, v).done();
  const nlohmann::json scan_counts = {{"pairs", scan.pairs}, {"local_minima", scan.local_minima}, {"after_contacts", scan.after_contacts}};
  return ok && meta.text(1, "scan_counts").text(2, scan_counts.dump()).done();
}

// clips: one row per clip with its first row in the frames table.
bool write_clips(Db& d, const Prepared& p, const std::vector<int>& first) {
  bool ok = true;
  SEGUE_ASSERT(p.variation.size() == p.clips.size(), "write_clips: a variation per clip");
  St cl(d, "INSERT INTO clips(id, name, path, hash, first_row, frames, frame_time, variation) VALUES(?,?,?,?,?,?,?,?)");
  for (std::size_t c = 0; c < p.clips.size(); ++c)
    ok = ok &&
        cl.integer(1, static_cast<long long>(c))
            .text(2, p.names[c])
            .text(3, p.paths[c])
            .text(4, p.hashes[c])
            .integer(5, first[c])
            .integer(6, p.clips[c].num_frames())
            .real(7, p.clips[c].frame_time())
            .real(8, p.variation[c])
            .done();
  return ok;
}

// frames: one row per frame with its contacts, component and pose.
bool write_frames(Db& d, const Prepared& p, const std::vector<int>& first, const TransitionGraph& g, std::string& bad) {
  bool ok = true;
  // Frames and transitions go in batches of rows per statement: one sqlite3_step per batch
  // halves the cost of 185k transition rows (Bandai); the last, partial batch has its own
  // statement.
  const int J = p.skeleton.num_joints();
  const std::size_t pose_values = static_cast<std::size_t>(J) * 7;
  constexpr int kFrameBatch = 32;
  std::vector<double> poses(pose_values * kFrameBatch);
  struct Row {
    int clip, frame, row;
  };
  std::vector<Row> rows;
  rows.reserve(first.back());
  for (std::size_t c = 0; c < p.clips.size(); ++c)
    for (int f = 0; f < p.clips[c].num_frames(); ++f) rows.push_back({static_cast<int>(c), f, first[c] + f});
  SEGUE_ASSERT(p.cluster.size() == rows.size(), "write_frames: a cluster per frame");
  const std::string frame_sql = "INSERT INTO frames(row, clip, frame, contacts, component, cluster, pose) VALUES", frame_values = "(?,?,?,?,?,?,?)";
  St fr_batch(d, batch_sql(frame_sql, frame_values, kFrameBatch).c_str()), fr_one(d, batch_sql(frame_sql, frame_values, 1).c_str());
  for (std::size_t k = 0; k < rows.size() && ok;) {
    const bool full = k + kFrameBatch <= rows.size();
    St& st = full ? fr_batch : fr_one;
    const int m = full ? kFrameBatch : 1;
    for (int i = 0; i < m; ++i) {
      const Row& fr_row = rows[k + static_cast<std::size_t>(i)];
      const Clip& clip = p.clips[fr_row.clip];
      double* x = poses.data() + static_cast<std::size_t>(i) * pose_values;
      for (int j = 0; j < J; ++j, x += 7) {
        const Quat q = clip.rotation(fr_row.frame, j);
        const Vec3 t = clip.translation(fr_row.frame, j);
        x[0] = q.w;
        x[1] = q.x;
        x[2] = q.y;
        x[3] = q.z;
        x[4] = t.x;
        x[5] = t.y;
        x[6] = t.z;
        if (!std::isfinite(q.w + q.x + q.y + q.z + t.x + t.y + t.z)) {
          bad = "clip '" + p.names[fr_row.clip] + "', frame " + std::to_string(fr_row.frame) + ": a pose value is not finite";
          return false;
        }
      }
      const int b = 7 * i;
      const auto ur = static_cast<std::size_t>(fr_row.row);
      st.integer(b + 1, fr_row.row)
          .integer(b + 2, fr_row.clip)
          .integer(b + 3, fr_row.frame)
          .integer(b + 4, p.contacts[ur])
          .integer(b + 5, g.component[ur])
          .integer(b + 6, p.cluster[ur]);
      sqlite3_bind_blob(st.get(), b + 7, poses.data() + static_cast<std::size_t>(i) * pose_values, static_cast<int>(pose_values * sizeof(double)),
                        SQLITE_STATIC);
    }
    ok = st.done();
    k += static_cast<std::size_t>(m);
  }
  return ok;
}

// transitions: the pruned transitions.
bool write_transitions(Db& d, const TransitionGraph& g) {
  constexpr int kTransitionBatch = 64;
  bool ok = true;
  const std::string tr_sql = "INSERT INTO transitions(from_row, to_row, distance, probability) VALUES", tr_values = "(?,?,?,?)";
  St tr_batch(d, batch_sql(tr_sql, tr_values, kTransitionBatch).c_str()), tr_one(d, batch_sql(tr_sql, tr_values, 1).c_str());
  for (std::size_t k = 0; k < g.transitions.size() && ok;) {
    const bool full = k + kTransitionBatch <= g.transitions.size();
    St& st = full ? tr_batch : tr_one;
    const int m = full ? kTransitionBatch : 1;
    for (int i = 0; i < m; ++i) {
      const Transition& t = g.transitions[k + static_cast<std::size_t>(i)];
      st.integer(4 * i + 1, t.from)
          .integer(4 * i + 2, t.to)
          .real(4 * i + 3, static_cast<double>(t.distance))
          .real(4 * i + 4, static_cast<double>(t.probability));
    }
    ok = st.done();
    k += static_cast<std::size_t>(m);
  }
  return ok;
}

// candidates: per source clip, its candidates as packed records.
bool write_candidates(Db& d, const Prepared& p, const std::vector<int>& first, const CandidateScan& scan) {
  bool ok = true;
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
  return ok;
}

// tags: one row per range, clip by id.
bool write_tags(Db& d, const Prepared& p) {
  bool ok = true;
  St t(d, "INSERT INTO tags(clip, first_frame, last_frame, tag) VALUES(?,?,?,?)");
  for (const TagRange& r : p.tags) {
    const auto it = std::find(p.names.begin(), p.names.end(), r.clip);
    SEGUE_ASSERT(it != p.names.end(), "write_tags: a tag on a clip the database does not hold");
    ok = ok && t.integer(1, it - p.names.begin()).integer(2, r.first).integer(3, r.last).text(4, r.tag).done();
  }
  return ok;
}

// blobs: the candidates' distance histogram and the connect rule's clip pairs ("clip_bests": the
// lists' keep as int32, then each held pair's best as from, to int32 and distance float32, sorted
// by position; files before it hold "pair_best", every ordered pair's best, clips^2 entries).
bool write_blobs(Db& d, const CandidateScan& scan) {
  bool ok = true;
  const auto sparse = scan.histogram.to_sparse();
  St bl(d, "INSERT INTO blobs(name, data) VALUES(?, ?)");
  ok = ok && bl.text(1, "histogram").blob(2, sparse.data(), static_cast<int>(sparse.size() * sizeof(std::uint64_t))).done();
  std::string pb;
  put_le(pb, static_cast<std::int32_t>(scan.pair_best.empty() ? ClipPairBests::kKeep : scan.pair_best.keep()));
  for (const Candidate& c : scan.pair_best.entries()) {
    put_le(pb, static_cast<std::int32_t>(c.from));
    put_le(pb, static_cast<std::int32_t>(c.to));
    put_le(pb, c.distance);
  }
  ok = ok && bl.text(1, "clip_bests").blob(2, pb.data(), static_cast<int>(pb.size())).done();
  return ok;
}
}  // namespace

// match_features: per clip, its raw motion-matching features (match/features.h) as float32 frames x
// values, computed from the clips with the stored schema.
bool write_match(Db& d, const Prepared& p, const MatchSchema& schema, const std::vector<int>& joints, std::string& bad) {
  St ins(d, "INSERT INTO match_features(clip, data) VALUES(?, ?)");
  std::vector<float> raw;
  std::string blob;
  for (std::size_t c = 0; c < p.clips.size(); ++c) {
    raw.clear();
    clip_match_features(p.skeleton, p.clips[c], schema, joints, raw);
    if (!std::all_of(raw.begin(), raw.end(), [](float v) { return std::isfinite(v); })) {
      bad = "clip '" + p.names[c] + "': its motion-matching features are not finite (positions or velocities beyond float range)";
      return false;
    }
    blob.clear();
    for (const float v : raw) put_le(blob, v);
    if (!ins.ok() || !ins.integer(1, static_cast<long long>(c)).blob(2, blob.data(), static_cast<int>(blob.size())).done()) return false;
  }
  return true;
}

namespace {
// What every reader refuses is never written (fuzz_database: a crafted frame time made prune write
// NaN features that replaced the file, then failed to read back). Cheap next to the write: one
// pass over values already in memory; poses and match features are checked as write_frames and
// write_match pack them.
Status check_values(const Prepared& p, const CandidateScan& scan, float cap, const TransitionGraph& g, const std::string& path) {
  const auto bad = [&](const std::string& what) { return Error("motion database: not written: " + what, path); };
  if (!(std::isfinite(g.sigma) && g.sigma > 0) || !(std::isfinite(cap) && cap >= 0)) return bad("sigma or the candidates' cap is not a positive finite number");
  for (std::size_t c = 0; c < p.clips.size(); ++c) {
    const double ft = p.clips[c].frame_time(), v = p.variation[c];
    if (!(ft >= kMinFrameTime && ft <= kMaxFrameTime)) return bad("clip '" + p.names[c] + "': frame time outside 0.0001 to 1 s");
    if (!(std::isfinite(v) && v > 0 && v <= 1e6)) return bad("clip '" + p.names[c] + "': its variation is not a positive finite number");
  }
  for (const Transition& t : g.transitions)
    if (!(std::isfinite(t.distance) && t.distance >= 0 && std::isfinite(t.probability))) return bad("a transition's distance or probability is not finite");
  for (const Candidate& c : scan.candidates)
    if (!(std::isfinite(c.distance) && c.distance >= 0)) return bad("a candidate's distance is not finite");
  return Ok{};
}
}  // namespace

// The schema, every table, then the atomic replace (detail/format.h).
Status write_all(const std::string& given, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan, float cap,
                 const TransitionGraph& g) {
  auto resolved = resolve_output(given);  // through a symlink: the link stays, its target is replaced
  if (!resolved) return resolved.error();
  const std::string& db_path = *resolved;
  auto match_joints = schema_joints(o.match, p.skeleton);
  if (!match_joints) return Error(match_joints.error().message, db_path);
  if (auto s = check_values(p, scan, cap, g, db_path); !s) return s.error();
  remove_stale_temporaries(db_path);  // the caller holds the writer lock
  const std::string tmp = db_path + ".tmp-" + std::to_string(::getpid());
  for (const char* ext : {"", "-journal", "-wal", "-shm"}) ::unlink((tmp + ext).c_str());
  Db d;
  if (auto s = open_db(d, tmp, true); !s) return s.error();
  // 64 KiB pages: a third less time to commit and sync than 4 KiB ones for the ~30 MB of a
  // Bandai-sized database (poses are 1.3 KB each, candidate blobs ~100 KB).
  if (!d.try_exec("PRAGMA page_size=65536") || !d.try_exec("PRAGMA journal_mode=OFF") || !d.try_exec("PRAGMA synchronous=OFF") ||
      !d.try_exec("PRAGMA cache_size=-131072") || !d.try_exec("BEGIN"))
    return d.error("cannot start a transaction");
  const char* schema =
      "DROP TABLE IF EXISTS meta; DROP TABLE IF EXISTS clips; DROP TABLE IF EXISTS frames; DROP TABLE IF EXISTS transitions;"
      "DROP TABLE IF EXISTS candidates; DROP TABLE IF EXISTS blobs; DROP TABLE IF EXISTS tags; DROP TABLE IF EXISTS match_features;"
      "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
      "CREATE TABLE clips(id INTEGER PRIMARY KEY, name TEXT UNIQUE, path TEXT, hash TEXT, first_row INTEGER, frames INTEGER, frame_time REAL, variation REAL);"
      "CREATE TABLE frames(row INTEGER PRIMARY KEY, clip INTEGER, frame INTEGER, contacts INTEGER, component INTEGER, cluster INTEGER, pose BLOB);"
      "CREATE TABLE transitions(from_row INTEGER, to_row INTEGER, distance REAL, probability REAL, PRIMARY KEY(from_row, to_row)) WITHOUT ROWID;"
      "CREATE TABLE candidates(clip INTEGER PRIMARY KEY, data BLOB);"
      "CREATE TABLE blobs(name TEXT PRIMARY KEY, data BLOB);"
      "CREATE TABLE tags(clip INTEGER, first_frame INTEGER, last_frame INTEGER, tag TEXT);"
      "CREATE TABLE match_features(clip INTEGER PRIMARY KEY, data BLOB);";
  if (!d.try_exec(schema)) {
    Error e = d.error("cannot create tables");
    d.try_exec("ROLLBACK");
    return e;
  }
  std::vector<int> first(p.clips.size() + 1, 0);
  std::string bad;  // why write_frames or write_match refused, if one did
  for (std::size_t c = 0; c < p.clips.size(); ++c) first[c + 1] = first[c] + p.clips[c].num_frames();
  const bool ok = write_meta(d, p, w, o, scan, cap, g) && write_clips(d, p, first) && write_frames(d, p, first, g, bad) && write_transitions(d, g) &&
      write_candidates(d, p, first, scan) && write_blobs(d, scan) && write_tags(d, p) && write_match(d, p, o.match, *match_joints, bad);
  // Rollback-journal mode: every write replaces the whole file, so readers never meet a writer in
  // the file and need no WAL; readers of a WAL file leave DB-wal and DB-shm beside it.
  if (!ok || !d.try_exec("COMMIT") || !d.try_exec("PRAGMA journal_mode=DELETE")) {
    Error e = bad.empty() ? d.error("writing failed") : Error("motion database: not written: " + bad, db_path);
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
  if (auto s = replace_file(tmp, db_path, given); !s) {
    ::unlink(tmp.c_str());
    return Error("motion database: " + s.error().message, given);
  }
  ::unlink((db_path + "-wal").c_str());
  ::unlink((db_path + "-shm").c_str());
  return Ok{};
}

Result<std::map<std::string, std::string>> read_meta(Db& d) {
  std::map<std::string, std::string> meta;
  St q(d, "SELECT key, value FROM meta");
  if (!q.ok()) return d.error("cannot read");
  while (q.row()) meta[q.col_text(0)] = q.col_text(1);
  if (meta["schema_version"] != std::to_string(kSchema)) {
    const std::string v = meta["schema_version"];
    const bool older = !v.empty() && std::atoi(v.c_str()) < kSchema;
    std::string how = "rebuild it with segue build";
    if (older) {
      // The clips table of every older schema names the source files: say the command.
      std::vector<std::string> paths;
      if (St c(d, "SELECT path FROM clips ORDER BY id"); c.ok())
        while (c.row()) paths.push_back(c.col_text(0));
      std::string cmd = "segue build " + shell_quote(d.path());
      for (std::size_t k = 0; k < std::min<std::size_t>(paths.size(), 6); ++k) cmd += " " + shell_quote(paths[k]);
      if (paths.size() > 6) cmd += " ... (" + std::to_string(paths.size()) + " files: sqlite3 " + shell_quote(d.path()) + " 'SELECT path FROM clips')";
      how = "rebuild it from its sources with the options it was built with: " + cmd +
          "; schema 3 judges transitions per pair of clips (add --sigma-rule clip_pairs for the old single sigma)";
    }
    const bool newer = !v.empty() && std::atoi(v.c_str()) > kSchema;
    if (newer) how = "open it with the segue that wrote it, or rebuild it with this one (segue build DB CLIPS...)";
    return Error("motion database schema " + v +
                     (older       ? ", written by an older segue"
                          : newer ? ", written by a newer segue"
                                  : "") +
                     " (this segue reads " + std::to_string(kSchema) + "): " + how,
                 d.path());
  }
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

Result<ClipRows> read_clip_rows(Db& d, const std::string& path) {
  ClipRows r;
  St c(d,
       "SELECT name, path, hash, first_row, frames, frame_time, typeof(first_row), typeof(frames), typeof(frame_time), variation, typeof(variation) FROM clips "
       "ORDER BY id");
  if (!c.ok()) return Error("motion database: no clips table", path);
  long long next = 0;
  while (c.row()) {
    const std::string at = "motion database: clips table, clip " + std::to_string(r.names.size() + 1) + ": ";
    if (c.col_null(0) || c.col_text(0).empty()) return Error(at + "no name", path);
    if (c.col_text(6) != "integer" || c.col_text(7) != "integer" || (c.col_text(8) != "real" && c.col_text(8) != "integer"))
      return Error(at + "first_row, frames and frame_time must be numbers", path);
    const long long first = c.col_int(3), frames = c.col_int(4);
    const double ft = c.col_real(5);
    if (frames < 1) return Error(at + "frames " + std::to_string(frames) + " (at least 1)", path);
    if (first != next) return Error(at + "first_row " + std::to_string(first) + " (the rows before it end at " + std::to_string(next) + ")", path);
    if (!(ft >= kMinFrameTime && ft <= kMaxFrameTime)) {
      char v[32];
      std::snprintf(v, sizeof v, "%g", ft);
      return Error(at + "frame_time " + v + " s (from 0.0001 to 1 s)", path);
    }
    const double var = c.col_real(9);
    if ((c.col_text(10) != "real" && c.col_text(10) != "integer") || !std::isfinite(var) || var <= 0 || var > 1e6)
      return Error(at + "variation must be a positive number", path);
    next = first + frames;
    if (next > kMaxDatabaseFrames) return Error(at + "more than " + std::to_string(kMaxDatabaseFrames) + " frames in all", path);
    if (std::find(r.names.begin(), r.names.end(), c.col_text(0)) != r.names.end()) return Error(at + "name '" + c.col_text(0) + "' appears twice", path);
    r.names.push_back(c.col_text(0));
    r.paths.push_back(c.col_text(1));
    r.hashes.push_back(c.col_text(2));
    r.first.push_back(static_cast<int>(first));
    r.frames.push_back(static_cast<int>(frames));
    r.frame_time.push_back(ft);
    r.variation.push_back(var);
  }
  if (r.names.empty()) return Error("motion database: no clips", path);
  r.total = static_cast<int>(next);
  // Before anything is sized by the clips table: it must agree with the frames it describes.
  St n(d, "SELECT COUNT(*) FROM frames");
  if (!n.ok() || !n.row()) return Error("motion database: no frames table", path);
  if (n.col_int(0) != r.total)
    return Error("motion database: the clips table describes " + std::to_string(r.total) + " frames, the frames table holds " + std::to_string(n.col_int(0)),
                 path);
  return r;
}

Result<Transition> checked_transition(long long from, long long to, double distance, double probability, int frames, const std::string& path) {
  if (from < 0 || from >= frames || to < 0 || to >= frames || !std::isfinite(distance) || distance < 0 || !std::isfinite(probability) || probability < 0 ||
      probability > 1)
    return Error("motion database: damaged transitions table (row " + std::to_string(from) + " -> " + std::to_string(to) + ")", path);
  return Transition{static_cast<int>(from), static_cast<int>(to), static_cast<float>(distance), static_cast<float>(probability)};
}

// Clips (poses), contacts and components from the frames table, every row checked.
Status read_clips(Db& d, const std::string& path, int joints, const ClipRows& rows, std::vector<Clip>& clips, std::vector<std::uint8_t>& contacts,
                  std::vector<int>& component, std::vector<int>* cluster) {
  clips.clear();
  for (std::size_t k = 0; k < rows.names.size(); ++k) clips.emplace_back(joints, rows.frames[k], rows.frame_time[k]);
  const int total = rows.total;
  contacts.assign(total, 0);
  component.assign(total, -1);
  if (cluster) cluster->assign(static_cast<std::size_t>(total), 0);
  St f(d, "SELECT row, clip, frame, contacts, component, cluster, pose FROM frames ORDER BY row");
  if (!f.ok()) return Error("motion database: no frames table", path);
  int seen = 0;
  const std::size_t bytes = static_cast<std::size_t>(joints) * 7 * sizeof(double);
  std::vector<double> x(static_cast<std::size_t>(joints) * 7);
  while (f.row()) {
    const long long row = f.col_int(0), ci = f.col_int(1), fr = f.col_int(2), ct = f.col_int(3), comp = f.col_int(4);
    const auto bad = [&](const std::string& what) { return Error("motion database: damaged frames table (row " + std::to_string(row) + "): " + what, path); };
    if (row != seen) return bad("rows must run 0, 1, 2, ... (expected " + std::to_string(seen) + ")");
    if (ci < 0 || static_cast<std::size_t>(ci) >= clips.size()) return bad("clip " + std::to_string(ci) + " is not in the clips table");
    if (fr < 0 || fr >= rows.frames[ci] || row != rows.first[ci] + fr) return bad("frame " + std::to_string(fr) + " is not that row of its clip");
    if (ct < 0 || ct > 3) return bad("contacts " + std::to_string(ct) + " (bits for two feet)");
    if (comp < -1 || comp >= total) return bad("component " + std::to_string(comp));
    const long long cl = f.col_int(5);
    if (cl < 0 || cl >= kMaxClusters) return bad("cluster " + std::to_string(cl) + " (0.." + std::to_string(kMaxClusters - 1) + ")");
    if (cluster) (*cluster)[row] = static_cast<int>(cl);
    if (f.col_blob(6).size() != bytes) return bad("pose of " + std::to_string(f.col_blob(6).size()) + " bytes, expected " + std::to_string(bytes));
    contacts[row] = static_cast<std::uint8_t>(ct);
    component[row] = static_cast<int>(comp);
    std::memcpy(x.data(), f.col_blob(6).data(), bytes);
    Clip& clip = clips[ci];
    for (int j = 0; j < joints; ++j) {
      const double* v = x.data() + static_cast<std::size_t>(j) * 7;
      for (int k = 0; k < 7; ++k)
        if (!std::isfinite(v[k]) || std::abs(v[k]) > 1e12) return bad("a pose value that is not a finite number");
      const double norm = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
      if (norm < 0.25 || norm > 4) return bad("a rotation that is not a unit quaternion");
      clip.rotation(static_cast<int>(fr), j) = Quat{v[0], v[1], v[2], v[3]};
      clip.translation(static_cast<int>(fr), j) = Vec3{v[4], v[5], v[6]};
    }
    ++seen;
  }
  if (seen != total) return Error("motion database: damaged frames table (" + std::to_string(seen) + " frames for " + std::to_string(total) + ")", path);
  return Ok{};
}

// The connect rule's clip pairs from "clip_bests" (or, in files before it, the clips^2 entries of
// "pair_best"), each entry checked: a candidate from one clip to another.
Status read_clip_bests(Db& d, const std::string& path, const ClipRows& rows, CandidateScan& scan) {
  const int C = static_cast<int>(rows.names.size());
  std::vector<int> clip_of(static_cast<std::size_t>(std::max(rows.total, 0)), 0);
  for (int k = 0; k < C; ++k) std::fill_n(clip_of.begin() + rows.first[k], rows.frames[k], k);
  const auto damaged = [&](const std::string& what) { return Error("motion database: damaged clip-pair bests (" + what + ")", path); };
  std::string blob;
  bool dense = false;
  {
    St q(d, "SELECT data FROM blobs WHERE name = 'clip_bests'");
    if (q.row()) {
      blob.assign(reinterpret_cast<const char*>(q.col_blob(0).data()), q.col_blob(0).size());
    } else {
      St old(d, "SELECT data FROM blobs WHERE name = 'pair_best'");
      if (!old.row()) return damaged("none stored");
      blob.assign(reinterpret_cast<const char*>(old.col_blob(0).data()), old.col_blob(0).size());
      dense = true;
      if (blob.size() != static_cast<std::size_t>(C) * static_cast<std::size_t>(C) * 12) return damaged("not one per pair of clips");
    }
  }
  std::int32_t keep = ClipPairBests::kKeep;
  std::size_t at = 0;
  if (!dense) {
    if (blob.size() < 4 || (blob.size() - 4) % 12 != 0) return damaged("a blob of " + std::to_string(blob.size()) + " bytes");
    std::memcpy(&keep, blob.data(), 4);
    if (keep < 1 || keep > (1 << 20)) return damaged("keep " + std::to_string(keep));
    at = 4;
  }
  std::vector<Candidate> entries;
  for (std::size_t i = 0; at + 12 <= blob.size(); at += 12, ++i) {
    std::int32_t from, to;
    Candidate c;
    std::memcpy(&from, blob.data() + at, 4);
    std::memcpy(&to, blob.data() + at + 4, 4);
    std::memcpy(&c.distance, blob.data() + at + 8, 4);
    c.from = from;
    c.to = to;
    if (dense && c.distance >= kNoCandidate) continue;  // no candidate for this pair
    const bool rows_ok = from >= 0 && to >= 0 && from < rows.total && to < rows.total;
    if (!rows_ok || !std::isfinite(c.distance) || c.distance < 0 || clip_of[from] == clip_of[to]) {
      if (dense && rows_ok && clip_of[from] == clip_of[to]) continue;  // old files held pairs within a clip too
      return damaged("entry " + std::to_string(i + 1));
    }
    if (dense &&
        (static_cast<std::size_t>(clip_of[from]) != i / static_cast<std::size_t>(C) ||
         static_cast<std::size_t>(clip_of[to]) != i % static_cast<std::size_t>(C)))
      return damaged("entry " + std::to_string(i + 1) + " not of its pair of clips");
    entries.push_back(c);
  }
  scan.clips = C;
  scan.pair_best.reset(C);  // this build's keep: a file's other keep is re-ranked
  scan.pair_best.assign(C, entries, [&](int r) { return clip_of[static_cast<std::size_t>(r)]; });
  return Ok{};
}

// Long: every table of one snapshot read in order inside one read transaction, each a few
// checked lines; kept together so no read can fall outside the snapshot.
Result<Stored> read_stored(const std::string& db_path, bool with_clips) {
  Db d;
  if (auto s = open_db(d, db_path, false); !s) return s.error();
  if (!d.try_exec("BEGIN")) return d.error("cannot start a read transaction");  // one snapshot
  auto meta = read_meta(d);
  if (!meta) return meta.error();
  Stored st;
  if (auto s = read_stored_parameters((*meta)["parameters"], st.options); !s) return Error(s.error().message, db_path);
  st.cap = static_cast<float>(std::atof((*meta)["cap"].c_str()));
  auto skel = skeleton_of(*meta, db_path);
  if (!skel) return skel.error();
  Prepared& p = st.prepared;
  p.skeleton = std::move(skel).value();
  p.signature = (*meta)["signature"];
  p.rig_family = meta->count("rig_family") ? (*meta)["rig_family"] : std::string(kMixedRigs);  // older files: unknown
  p.rig = (*meta)["rig"];
  p.rig_clip = (*meta)["rig_clip"];
  std::vector<int> component;
  auto rows = read_clip_rows(d, db_path);
  if (!rows) return rows.error();
  p.names = rows->names;
  p.variation = rows->variation;
  if (with_clips) {
    p.paths = rows->paths;
    p.hashes = rows->hashes;
    if (auto s = read_clips(d, db_path, p.skeleton.num_joints(), *rows, p.clips, p.contacts, component, &p.cluster); !s) return s.error();
  } else {
    for (std::size_t k = 0; k < rows->names.size(); ++k) p.clips.emplace_back(0, rows->frames[k], rows->frame_time[k]);  // frame counts only
  }
  {
    St q(d, "SELECT data FROM candidates ORDER BY clip");
    if (!q.ok()) return Error("motion database: no candidates table (rebuild it with segue build)", db_path);
    while (q.row()) {
      const auto* b = q.col_blob(0).data();
      if (q.col_blob(0).size() % 12 != 0)
        return Error("motion database: damaged candidates (a blob of " + std::to_string(q.col_blob(0).size()) + " bytes)", db_path);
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
    if (!q.ok()) return Error("motion database: no blobs table", db_path);
    if (q.row()) {
      if (q.col_blob(0).size() % sizeof(std::uint64_t) != 0) return Error("motion database: damaged distance histogram", db_path);
      std::vector<std::uint64_t> sparse(q.col_blob(0).size() / sizeof(std::uint64_t));
      if (!sparse.empty()) std::memcpy(sparse.data(), q.col_blob(0).data(), sparse.size() * sizeof(std::uint64_t));
      st.scan.histogram = DistanceHistogram::from_sparse(sparse);
    }
  }
  {
    if (auto s = read_clip_bests(d, db_path, *rows, st.scan); !s) return s.error();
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
    if (c.from < 0 || c.from >= n || c.to < 0 || c.to >= n || !std::isfinite(c.distance) || c.distance < 0)
      return Error("motion database: damaged candidates", db_path);
  if (!std::isfinite(st.cap) || st.cap < 0) return Error("motion database: damaged candidate cap", db_path);
  auto tags = read_tag_rows(d, db_path, *rows);
  if (!tags) return tags.error();
  p.tags = std::move(tags).value();
  return st;
}

Result<std::vector<TagRange>> read_tag_rows(Db& d, const std::string& path, const ClipRows& rows) {
  std::vector<TagRange> out;
  St q(d,
       "SELECT clip, first_frame, last_frame, tag, typeof(clip), typeof(first_frame), typeof(last_frame), typeof(tag) FROM tags ORDER BY clip, first_frame, "
       "last_frame, tag");
  if (!q.ok()) return Error("motion database: no tags table", path);
  while (q.row()) {
    const long long c = q.col_int(0), a = q.col_int(1), b = q.col_int(2);
    const std::string at =
        "motion database: damaged tags table (clip " + std::to_string(c) + ", frames " + std::to_string(a) + ".." + std::to_string(b) + "): ";
    if (q.col_text(4) != "integer" || q.col_text(5) != "integer" || q.col_text(6) != "integer" || q.col_text(7) != "text")
      return Error(at + "clip, first_frame and last_frame must be integers and tag text", path);
    if (c < 0 || static_cast<std::size_t>(c) >= rows.names.size()) return Error(at + "no such clip", path);
    if (a < 0 || b < a || b >= rows.frames[c]) return Error(at + "frames outside the clip's 0.." + std::to_string(rows.frames[c] - 1), path);
    if (auto s = check_tag(q.col_text(3)); !s) return Error(at + s.error().message, path);
    out.push_back({rows.names[c], static_cast<int>(a), static_cast<int>(b), q.col_text(3)});
  }
  return out;
}

std::vector<std::uint8_t> rules_of(const std::vector<TagRange>& tags, const std::vector<std::string>& names, const std::vector<int>& first, int total) {
  std::vector<std::uint8_t> r;
  for (const TagRange& t : tags) {
    const std::uint8_t bit = t.tag == kExcludeTag ? kNeverPlay : t.tag == kNoEnterTag ? kNoEnter : 0;
    if (!bit) continue;
    const auto it = std::find(names.begin(), names.end(), t.clip);
    SEGUE_ASSERT(it != names.end(), "rules_of: a tag on a clip that is not there");
    if (r.empty()) r.assign(total, 0);
    const int base = first[it - names.begin()];
    for (int f = t.first; f <= t.last; ++f) r[base + f] |= bit;
  }
  return r;
}

}  // namespace segue::detail
