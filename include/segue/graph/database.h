#pragma once
// The motion database file (SQLite): clips on one skeleton, their frames, foot contacts, the
// pruned transitions with distance and probability, the strongly connected component and the
// build parameters. A build is one transaction: an interrupted build leaves the previous
// database as it was. Schema (version 1):
//   meta(key PRIMARY KEY, value)       kind, schema_version, definition, sigma, counts, skeleton (BVH text)
//   clips(id PRIMARY KEY, name UNIQUE, path, hash, first_row, frames, frame_time)
//   frames(row PRIMARY KEY, clip, frame, contacts, component, pose BLOB)   pose: joints x (w x y z, tx ty tz) doubles
//   transitions(from_row, to_row, distance, probability, PRIMARY KEY(from_row, to_row))
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/graph/transitions.h"

namespace segue {

struct DatabaseOptions {
  TransitionOptions transitions;
  bool retarget = true;                 // onto `definition`; false: every clip must share one skeleton
  std::string definition = "humanoid";
};

struct DatabaseInfo {
  std::vector<std::string> clips;       // names (file stems, made unique)
  std::vector<int> clip_frames;
  int frames = 0;
  long long transitions = 0;
  int frames_in_largest = 0;
  double sigma = 0;
  PruneCounts counts;
  std::string definition;               // "" when built without retargeting
};

// `inputs`: motion files (.bvh, .amc) or folders searched recursively for them.
Result<DatabaseInfo> build_database(const std::string& db_path, const std::vector<std::string>& inputs, const DatabaseOptions& options = {});
Result<DatabaseInfo> read_database_info(const std::string& db_path);

struct TransitionChoice {
  std::string clip;
  int frame = 0;
  double probability = 0, distance = 0;
};
// The transitions leaving frame `frame` of clip `clip`, best first, with probability >= min_probability.
Result<std::vector<TransitionChoice>> transitions_at(const std::string& db_path, const std::string& clip, int frame, double min_probability = 0);

}  // namespace segue
