#pragma once
// Every synthesis parameter in one type, with its one JSON mapping and its one check, used by
// `segue synth` (its flags and --config FILE), the Python module (segue.synth(db, **options))
// and the viewer. The keys, which are the CLI's flag names with '_' for '-':
//   mode            random, base, plan, path, steer, match; absent: the mode plan, path or
//                   steer implies, else random                                           random
//   clip, frame     start clip (empty: the first in the largest component) and frame        "", 0
//   seconds         length, (0, 86400]; absent or 0 with a path: as long as the path needs  10
//   seed            random walks: the same database and seed give the same motion           1
//   plan            [{"from_clip", "from_frame", "to_clip", "to_frame"}, ...] or {"transitions": [...]}
//   path            [[x, z], ...] metres, {"points"|"catmull_rom"|"bezier": [...]}, or a built-in
//                   shape ("circle:2", synthesizer.h path_shape)
//   steer           [[time_s, direction_deg, speed_m_s], ...], or a script's text
//   blend           "inertialize" or "frames:N" (in-between frames, 0..120)               inertialize
//   half_life       inertialization, seconds [0.001, 10]                                    0.1
//   fix_feet, unlock_radius, release_half_life   foot locking (stream.h)                    true, 0.2, 0.1
//   max_join_score  jumps scoring above it refused where another choice exists (stream.h)  1.0
//   threshold       raise the database's threshold [0, 1] (0: as built)                     0
//   crop            random: stop at a dead end (false: hold the last frame)                 true
//   balance_kinds   random: each kind of clip about its share of the frames                  true
//   tags, tag_costs frames by tags, and {tag: factor > 0} costs (database/tags.h)            [], {}
//   min_segment, mean_segment   random walks, seconds                                       0.5, 1
//   beam, search_step, lookahead, progress_weight, carrot, path_correction, search_actions
//                   path following                                       32, 0.33, 1.33, 1, 1, 90, false
//   path_speed      path, and match along a path: the speed to keep, m/s [0.1, 20]         1.3
//   steering        {SteerTuning's fields} (steering.h)
//   matching        {MatchTuning's fields} (matching.h); "search_interval" may also be given
//                   at the top level, as `segue synth --search-interval` takes it
// Unknown keys and wrong types are errors that name the source and the key.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "segue/base/error.h"
#include "segue/synth/ground.h"
#include "segue/synth/matching.h"
#include "segue/synth/steering.h"
#include "segue/synth/stream.h"

namespace segue {

enum class SynthMode { Base, Random, Plan, Path, Steer, Match };
// The modes' names, as `segue synth --mode`, the report and the Python module spell them:
// base, random, plan, path, steer, match. An unknown name is an error that lists them.
std::string_view synth_mode_name(SynthMode mode);
Result<SynthMode> synth_mode_from_name(std::string_view name);

// One picked transition: leave clip `from_clip` after frame `from_frame`, continue at `to_frame`
// of `to_clip` (the options at a frame: transitions_at, `segue transitions`).
struct PlanStep {
  std::string from_clip;
  int from_frame = 0;
  std::string to_clip;
  int to_frame = 0;
};

// The longest output synthesize() makes: a day.
inline constexpr double kMaxSynthSeconds = 86400;

// Joins and feet: StreamOptions (stream.h).
// The shortest path modes path and match follow (metres; about one step).
inline constexpr double kMinPathMetres = 0.5;

struct SynthOptions : StreamOptions {
  SynthMode mode = SynthMode::Random;
  std::string clip;  // start clip (random, plan: the first step's clip if empty; base: required)
  int start_frame = 0;
  // Length of the output in seconds, in (0, kMaxSynthSeconds]. random, steer: exactly this;
  // base: the clip from start_frame to its end, cut at this; plan: the plan and then its last
  // clip to its end, cut at this; path (and match along a path): at most this, and 0 means as long
  // as the path needs.
  double seconds = 10;
  std::uint64_t seed = 1;
  std::vector<PlanStep> plan;
  double min_probability = 0;                    // raise the database's threshold (0: as built)
  double min_segment = 0.5, mean_segment = 1.0;  // seconds (random walks)
  // A walk that reaches a dead end anyway (an unpruned database) stops there (crop) or holds its
  // last frame for the rest of `seconds`.
  bool crop = true;
  // Random walks: each kind of motion (clips by name without their trailing number: walk_001 and
  // walk_002 are one kind) gets about its share of the database's frames (synthesizer.cpp,
  // random_walk). Without it a walk keeps to the best-connected kinds: an hour on the shared
  // Bandai set spent 54% on walks that are 32% of the data, 3.6% on runs that are 19%.
  bool balance_kinds = true;
  // Path following: a polyline on the ground (x, z in metres; the motion starts at its first
  // point, facing along it). A beam search over the graph looks `lookahead` seconds ahead in
  // steps of `step` seconds, minimizing the root's squared distance to the path while rewarding
  // progress along it, and commits one step at a time. Ends at the path's end, or after
  // `seconds` when that is not 0.
  std::vector<std::array<double, 2>> path;
  double step = 0.33, lookahead = 1.33;
  int beam = 32;
  double progress_weight = 1.0;  // reward per metre of progress, against squared metres of deviation per frame
  // Branch once per action (database/actions.h: options grouped by the pose clusters they lead
  // through) instead of once per transition (the 8 most probable): about half the planning
  // time, but paths are followed less closely, as pose clusters do not tell where an option
  // leads on the ground (docs/design_figures.md). Off by default.
  bool search_actions = false;
  // Heading correction while following a path: toward the path point `carrot` metres ahead, at
  // most `path_correction` degrees per second (0: the search alone).
  double carrot = 1.0;
  double path_correction = 90;
  // Steering (steering.h) from a script: from `time` seconds on, travel toward `yaw` (radians,
  // 0 = +Z, pi/2 = +X) at `speed` m/s. Runs `seconds`.
  struct SteerCommand {
    double time = 0, yaw = 0, speed = 1.3;
  };
  std::vector<SteerCommand> steer;
  SteerTuning steering;
  // Motion matching (matching.h) from the same script, or along `path` (toward the point
  // `carrot` metres ahead of the nearest, at `path_speed` m/s; ends at the path's end).
  MatchTuning matching;
  double path_speed = 1.3;
  // Frames the motion may use (every mode but base and plan): by tags, with cost factors.
  // Excluded frames are never played in any mode: base stops before them, a plan through them
  // is refused.
  TagLimits limits;

  // Every value in its range and the inputs the mode needs, and only those (the table above);
  // the error names the key.
  Status validate() const;
};

// The options as JSON: every key of the table above (steer directions in degrees).
nlohmann::json synth_options_to_json(const SynthOptions& options);
// Applies the keys present in `j` (an object) to `options`; `source` names a file or "options"
// in messages. A null value leaves the key as it was. Without "mode" the mode is what the inputs
// imply; without "seconds", a path's length. Does not validate: call validate() after.
Status synth_options_from_json(const nlohmann::json& j, SynthOptions& options, const std::string& source);
// The tuning of steering and of matching alone (the "steering" and "matching" objects above), for
// controllers made without SynthOptions (segue.Steering, segue.Matching).
Status steer_tuning_from_json(const nlohmann::json& j, SteerTuning& tuning, const std::string& source);
Status match_tuning_from_json(const nlohmann::json& j, MatchTuning& tuning, const std::string& source);
// A --config file's text as its JSON object; a syntax error gives line and column.
Result<nlohmann::json> synth_options_json(std::string_view text, const std::string& file);
// The same applied to `options` (synth_options_from_json).
Status synth_options_from_text(std::string_view text, SynthOptions& options, const std::string& file);

}  // namespace segue
