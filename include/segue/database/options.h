#pragma once
// Every build parameter of a motion database in one type, with its one JSON mapping and its one
// check. The same keys are used by `segue build --config FILE`, by the parameters a database
// stores (meta 'parameters', re-read by add and prune) and by the viewer:
//   threshold       P = exp(-D / sigma) kept at least this (0, 1]                       0.2
//   sigma           number, or null: from the data by sigma_rule                          null
//   sigma_rule      "variation" (per pair of clips, from their frame-to-frame variation),
//                   "clip_pairs" (one: median best distance between clips) or "quantile"  variation
//   sigma_quantile  the quantile of candidate distances for "quantile" (0, 1); giving it
//                   alone also selects the rule                                            0.5
//   variation_factor  "variation": sigma_ab = factor * (v_a + v_b) / 2                     2
//   keep            candidates kept down to this probability, for later thresholds        0.02
//   keep_per_frame, max_per_frame, connect_factor, window, trivial_frames                 64, 16, 10, 1, 10
//   transitions_at  "every_frame" or "contact_changes" (TransitionFrames)                  every_frame
//   contact_gap     contact_changes: seconds at most between two transition frames (0, 10]   0.5
//   prune           {"contacts", "local_maxima", "threshold", "connect", "trivial",
//                    "dead_ends": bool}                                                   all true
//   nu, height_weight                                                                      0.003, 1
//   length_unit     metres per length unit, or null: 1.7 m over the rest height           null
//   joint_weights   one weight per joint of the definition (as stored)                    the definition's
//   weights         {"JointName": w} by the definition's joint names (input only)
//   retarget, definition                                                                   true, "humanoid"
//   clusters        pose clusters (Lee's higher layer), or 0: clamp(sqrt(frames / 32), 2, 32)  0
//   mirror          a mirrored copy of every clip, stored as its own clip NAME_mirror      false
//   match           the motion-matching feature schema (match/schema.h)               Holden's 27 values
// Names are those of graph/transitions.h and graph/features.h, which say what each one does.
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "segue/base/error.h"
#include "segue/graph/features.h"
#include "segue/graph/transitions.h"
#include "segue/match/schema.h"

namespace segue {

struct DatabaseOptions {
  TransitionOptions transitions;
  bool retarget = true;  // onto `definition`; false: every clip must share one skeleton
  int clusters = 0;      // pose clusters (graph/clusters.h); 0: from the frame count
  bool mirror = false;   // also store each clip mirrored (retarget/mirror.h) as NAME_mirror
  std::string definition = "humanoid";
  MatchSchema match = default_match_schema();  // features stored for motion matching
  FeatureWeights weights;                      // joint weights empty: the definition's (or 1 each)
  std::optional<double> length_unit;           // metres per length unit; unset: 1.7 m over the skeleton's rest height
  DistributedScan* distributed = nullptr;
  // Evaluate every pair in full, without the scan's bounds (graph/transitions.h): the same
  // database, for comparison. bounded_scan: bounds whatever the size (by default only from
  // TransitionBuildInput's kBoundsFrom frames on). Runtime only, like distributed.
  bool full_scan = false, bounded_scan = false;
  // Called from the building thread: stage ("load", "pairs"), done and total units.
  std::function<void(const char* stage, long long done, long long total)> progress;
  // Told once when another process is writing the same database and this one waits for it
  // (up to lock_wait_seconds, then refused). Runtime only, like progress.
  std::function<void(const std::string& message)> notice;
  double lock_wait_seconds = 600;
  // Asked between stages (after reading, after features, after the scan, before writing): true
  // stops the build with "cancelled" and leaves the database as it was (Python's Ctrl-C; the
  // scan itself runs to its stage's end). Runtime only, like progress.
  std::function<bool()> cancelled;
  // A file that cannot be read or retargeted is skipped with a warning (DatabaseInfo::warnings,
  // each naming the file and why) instead of failing the whole build or add. Runtime only.
  bool skip_bad = false;

  // Every value in its range (the table above); the error names the key.
  Status validate() const;
};

// TransitionFrames by its name in the table above ("every_frame", "contact_changes").
const char* transition_frames_name(TransitionFrames frames);
Result<TransitionFrames> transition_frames_from_name(std::string_view name);

// The options as JSON, every key of the table (weights as joint_weights).
nlohmann::json options_to_json(const DatabaseOptions& options);
// Applies the keys present in `j` to `options`; unknown keys and wrong types are errors naming
// `source` (a file, or "stored parameters"). Named weights need the definition (retarget on).
// Does not validate: call validate() once everything is applied.
Status options_from_json(const nlohmann::json& j, DatabaseOptions& options, const std::string& source);
// The same from a --config file's text; a JSON syntax error gives its line and column.
Status options_from_text(std::string_view text, DatabaseOptions& options, const std::string& file);

}  // namespace segue
