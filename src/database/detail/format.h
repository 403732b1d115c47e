#pragma once
// The motion database's private pieces, shared by its source files (not installed):
//   inputs.cpp     motion files in: expand folders, load, retarget, name, contacts
//   format.cpp     the SQLite file: schema, one writer per table, the atomic replace, reading back
//   database.cpp   the pipeline: build, add, prune (features, the pair scan, pruning, write)
//   queries.cpp    what readers ask: info, load, the transitions at a frame, the clip matrix
// The schema itself is documented in segue/database/database.h.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "segue/base/sqlite.h"
#include "segue/database/database.h"

namespace segue::detail {

inline constexpr const char* kKind = "segue motion database";
inline constexpr int kSchema = 3;

using Db = sqlite::Database;
using St = sqlite::Statement;

// Clips on one skeleton with everything the scan and the file need.
inline constexpr const char* kMixedRigs = "mixed";

struct Prepared {
  Skeleton skeleton;
  std::string signature;  // of the clips' skeleton (the --no-retarget check)
  std::vector<Clip> clips;
  std::vector<std::string> names, paths, hashes;
  std::vector<std::uint8_t> contacts;  // per row
  std::vector<double> variation;       // per clip (FrameFeatures::variation)
  std::vector<int> cluster;            // per row: its pose cluster (graph/clusters.h)
  std::vector<TagRange> tags;          // annotations, clip by name
  // The clips' own skeleton when every clip has one family (joint names and parents): BVH text
  // of the first clip's skeleton with up to 30 of its frames, and that clip's file stem. Clips of
  // several families (or a database written before rigs were kept) have rig_family kMixedRigs
  // and no rig. Not kept without retargeting (the clips are then on their own skeleton).
  std::string rig_family, rig, rig_clip;

  std::vector<std::string> warnings;  // for the user (DatabaseInfo::warnings); not stored
};

// A database's clips, candidates and parameters, as loaded for add and prune.
struct Stored {
  DatabaseOptions options;
  Prepared prepared;
  CandidateScan scan;
  float cap = 0;
};

// ---- inputs.cpp
// Motion files (.bvh, .amc) named or found under folders, sorted, each once.
std::vector<std::string> expand(const std::vector<std::string>& inputs);
// Loads, retargets and names `files`, appending to `p` (which may hold a database's clips).
Status load_inputs(const std::vector<std::string>& files, const DatabaseOptions& o, Prepared& p);

// ---- lock.cpp
// One writer at a time per database: an advisory lock (flock) on DB.lock beside the file, held
// from reading what is stored to renaming the new file into place, so two `segue add` never both
// start from the same old file (one waits, up to wait_seconds, telling `notice` once). The lock
// file stays (removing it would race); it holds the writer's pid for the message.
class WriterLock {
 public:
  static Result<WriterLock> acquire(const std::string& db_path, const std::function<void(const std::string&)>& notice, double wait_seconds);
  WriterLock() = default;
  WriterLock(WriterLock&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  WriterLock& operator=(WriterLock&& o) noexcept;
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;
  ~WriterLock();  // removes the lock file, then unlocks

 private:
  int fd_ = -1;
  std::string path_;
};
// Temporary files of writers that died (DB.tmp-PID whose process is gone), removed under the lock.
void remove_stale_temporaries(const std::string& db_path);

// ---- format.cpp
// Opens (write: creates) a motion database; an existing file that is not one is refused untouched.
Status open_db(Db& d, const std::string& path, bool write);
// The build parameters as stored in meta 'parameters' (options.h's mapping, with the weights and
// length unit the build resolved), and back (validated; older spellings accepted).
nlohmann::json stored_parameters(const DatabaseOptions& o, const FeatureWeights& w);
Status read_stored_parameters(const std::string& text, DatabaseOptions& o);
// Writes the whole database to a temporary file beside db_path (no journal: nobody else sees it)
// and renames it over db_path, so a reader or a crash sees the old database or the new one, never
// a mix; also for add and prune, which rewrite everything.
Status write_all(const std::string& db_path, const Prepared& p, const FeatureWeights& w, const DatabaseOptions& o, const CandidateScan& scan, float cap,
                 const TransitionGraph& g);
// Reading validates every value before it is used (counts, offsets, indexes, blob sizes, finite
// numbers, NULLs): a crafted or damaged file is refused naming the table and row, and nothing
// read is trusted further than SQLite's own integrity. Readers take one read transaction, so a
// writer replacing the file meanwhile is never half seen.
inline constexpr long long kMaxDatabaseFrames = 50'000'000;  // ~ 115 hours at 120 fps
// Frame times a database holds: 1 to 10,000 frames per second. The build refuses a clip outside
// (velocities of a 1e-288 s frame overflow to inf and every feature after them is NaN), and the
// reader refuses a stored one, so what a build writes is what a reader takes.
inline constexpr double kMinFrameTime = 1e-4, kMaxFrameTime = 1.0;  // seconds

// The clips table, checked: names unique and non-empty, frames >= 1, rows contiguous from 0,
// frame times in [kMinFrameTime, kMaxFrameTime], and the total no more than the frames table holds.
struct ClipRows {
  std::vector<std::string> names, paths, hashes;
  std::vector<int> first, frames;
  std::vector<double> frame_time;
  std::vector<double> variation;
  int total = 0;
};
Result<ClipRows> read_clip_rows(Db& d, const std::string& path);
// A transitions row, checked: rows in [0, frames), distance finite and >= 0, probability in [0, 1].
Result<Transition> checked_transition(long long from, long long to, double distance, double probability, int frames, const std::string& path);
Result<std::map<std::string, std::string>> read_meta(Db& d);
Result<Skeleton> skeleton_of(const std::map<std::string, std::string>& meta, const std::string& path);
inline constexpr int kMaxClusters = 1 << 20;
Status read_clips(Db& d, const std::string& path, int joints, const ClipRows& rows, std::vector<Clip>& clips, std::vector<std::uint8_t>& contacts,
                  std::vector<int>& component, std::vector<int>* cluster = nullptr);
Result<Stored> read_stored(const std::string& db_path, bool with_clips);
// Opens the file for reading inside one read transaction: everything read through `d` is one
// snapshot, even while a writer renames a new file over the path (this connection keeps the file
// it opened).
Status open_snapshot(Db& d, const std::string& db_path);
// The tags table, every row checked against the clips.
Result<std::vector<TagRange>> read_tag_rows(Db& d, const std::string& path, const ClipRows& rows);
// Per row rule bytes (kNeverPlay, kNoEnter) of tags over clips with these first rows.
std::vector<std::uint8_t> rules_of(const std::vector<TagRange>& tags, const std::vector<std::string>& names, const std::vector<int>& first, int total);

}  // namespace segue::detail
