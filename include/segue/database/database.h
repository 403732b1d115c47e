#pragma once
// The motion database file (SQLite, rollback journal; every write replaces the file): clips on one skeleton, their frames, foot contacts, the
// candidates of the pair scan, the pruned transitions with distance and probability, the strongly
// connected component and every build parameter. Each build, add or prune is one transaction: an
// interrupted one leaves the previous database as it was. Schema (version 3; older files are
// refused with the command that rebuilds them):
//   meta(key PRIMARY KEY, value)   kind, schema_version, definition, sigma, cap, counts, parameters,
//                                  frames_in_largest, skeleton (BVH text of the skeleton, no frames)
//   clips(id PRIMARY KEY, name UNIQUE, path, hash, first_row, frames, frame_time, variation)
//                                  variation: FrameFeatures::variation (sigma per pair of clips)
//   frames(row PRIMARY KEY, clip, frame, contacts, component, cluster, pose BLOB)
//                                  pose: joints x (w x y z, tx ty tz) float64, little endian
//   transitions(from_row, to_row, distance, probability, PRIMARY KEY(from_row, to_row))
//   candidates(clip PRIMARY KEY, data BLOB)   per source clip: (from_row int32, to_row int32,
//                                  distance float32) records sorted by (from_row, to_row), every
//                                  local minimum with distance <= cap
//   tags(clip, first_frame, last_frame, tag)  annotations (database/tags.h), frames inclusive
//   blobs(name PRIMARY KEY, data BLOB)       'histogram': the candidates' distance histogram
//                                  (sparse uint64 bin, count pairs)
//   match_features(clip PRIMARY KEY, data BLOB)  per clip: its raw motion-matching features
//                                  (match/features.h) as float32 frames x values, for the schema
//                                  in the parameters' "match"; rewritten by every build, add,
//                                  prune and tag (a file without it gets them computed on load)
// `add` scans only the pairs that involve a new clip and merges them with the stored candidates,
// so its result equals a full build of all the clips; `prune` re-thresholds from the candidates.
#include <functional>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/database/options.h"
#include "segue/graph/transitions.h"
#include "segue/match/schema.h"

namespace segue {

struct BuildTimes {
  double load = 0, features = 0, pairs = 0, prune = 0, write = 0, total = 0;  // seconds
};

struct DatabaseInfo {
  std::vector<std::string> clips;  // names (file stems, made unique)
  std::vector<int> clip_frames;
  std::vector<int> clip_first_row;
  int frames = 0;
  long long transitions = 0, candidates = 0;
  int frames_in_largest = 0;
  double sigma = 0, min_probability = 0;                              // sigma: the one sigma, or the median over pairs of clips when per pair
  bool sigma_per_pair = false;                                        // sigma rule "variation": each pair of clips has its own
  TransitionFrames transition_frames = TransitionFrames::EveryFrame;  // what a candidate is: a local minimum, or a pair of contact-change frames
  double cap = 0;                                                     // candidates are kept up to this distance
  PruneCounts counts;
  std::string definition;  // "" when built without retargeting
  // Retargeted clips that all came from one rig (joint names and parents): that rig as BVH text
  // (skeleton and up to 30 frames of `rig_clip`), what synthesis writes onto by default. ""
  // when the clips came from several rigs, without retargeting, or in files before rigs were kept.
  std::string rig, rig_clip;
  std::string parameters;             // every build parameter, the JSON object stored in meta
  BuildTimes times;                   // of the operation that returned this (zero when only read)
  ScanWork work;                      // of the pair scan of the operation that returned this (bounds, pairs evaluated)
  std::vector<std::string> warnings;  // of the operation that returned this (e.g. a clip whose feet were not found)
};

// The pruning funnel as JSON {"pairs", "local_minima", "after_contacts", "after_threshold",
// "after_trivial", "after_frame_limit", "connected", "after_dead_ends"}: the database's meta
// 'counts', `segue graph --json` and segue.Database.info. counts_from_json needs every key.
nlohmann::json counts_to_json(const PruneCounts& counts);
Result<PruneCounts> counts_from_json(const nlohmann::json& j);
// What a database says about itself, as JSON: clips (names, frames, first rows), frames,
// transitions, candidates, frames_in_largest, sigma, sigma_per_pair, min_probability, cap,
// definition, parameters (the stored object), counts, times, scan, warnings.
nlohmann::json info_to_json(const DatabaseInfo& info);

// `inputs`: motion files (.bvh, .amc) or folders searched recursively for them.
Result<DatabaseInfo> build_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& options = {});
// Adds clips to a database with the parameters it was built with; the pair scan covers only the
// pairs that involve a new clip. (If the new sigma asks for candidates beyond the stored cap, all
// pairs are scanned again.) Clip names must stay unique: a clip already in the database is refused.
Result<DatabaseInfo> add_to_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& runtime = {});
// Re-prunes from the stored candidates with a new threshold (and sigma, 0 = keep the rule the
// database was built with), down to the probability the candidates were kept for.
Result<DatabaseInfo> prune_database(const std::string& db_path, double min_probability, double sigma = -1);
Result<DatabaseInfo> read_database_info(const std::string& db_path);
// Stores motion-matching features under a new schema (the transitions stay as they are).
// Errors: a joint the skeleton does not have.
Result<DatabaseInfo> set_match_schema(const std::string& db_path, const MatchSchema& schema);

// A clip by name: its exact name, or a file name or path whose stem is one ("walk.bvh",
// "data/walk.bvh" for "walk"). -1 when there is none.
int find_clip(const std::vector<std::string>& clips, const std::string& name);
// The error for a clip name that is not there, naming the closest clips (or those there are).
Error unknown_clip(const std::vector<std::string>& clips, const std::string& name, const std::string& db_path = {});

// A tag on frames first..last (inclusive) of a clip (database/tags.h says what tags do).
struct TagRange {
  std::string clip;
  int first = 0, last = 0;
  std::string tag;
};

struct TransitionChoice {
  std::string clip;
  int frame = 0;
  double probability = 0, distance = 0;
};
// The transitions leaving frame `frame` of clip `clip`, best first, with probability >= min_probability.
Result<std::vector<TransitionChoice>> transitions_at(const std::string& db_path, const std::string& clip, int frame, double min_probability = 0);

// Everything a synthesizer or a plot needs, read in one go.
struct MotionDatabase {
  DatabaseInfo info;
  Skeleton skeleton;
  std::vector<Clip> clips;
  std::vector<std::uint8_t> contacts;   // per row
  std::vector<int> component;           // per row: 0 in the largest strongly connected component
  std::vector<Transition> transitions;  // sorted by (from, to)
  std::vector<TagRange> tags;           // by clip id, then first frame
  std::vector<int> cluster;             // per row: its pose cluster (graph/clusters.h)
  int clusters = 0;                     // how many
  // Motion matching (match/features.h): the schema and every row's raw features, rows x values.
  MatchSchema match_schema;
  std::vector<float> match_features;
  int clip_of(int row) const;
};
Result<MotionDatabase> load_database(const std::string& db_path);

}  // namespace segue

namespace segue {
// Transitions from clip a to clip b at [a * clips + b], clips in id order.
Result<std::vector<long long>> transition_matrix(const std::string& db_path);
}  // namespace segue
