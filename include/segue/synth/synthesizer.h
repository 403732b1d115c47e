#pragma once
// Synthesis from a motion database (database/database.h): a stream of frames cut and pasted from
// its clips along its transitions, each new segment's root aligned to where the motion is
// (horizontal position and heading carried over, height and tilt kept: the 2003 thesis's relative
// coordinate system), joined by inertialization (default) or the 2003 thesis's in-between frames.
//
// Modes: base (play one clip from its first frame), random (a random walk over the transitions,
// deterministic for a seed), plan (transitions the user picked, in order). A walk never leaves
// the largest strongly connected component; if it still reaches a dead end it stops there
// (cropped). The threshold can be raised here without touching the database.
//
// Random walks: after a jump at least `min_segment` seconds play; then each frame with options
// jumps with probability 1 - exp(-frame_time / mean_segment), to an option drawn in proportion
// to its probability P = exp(-D / sigma) (Lee's per-frame normalization over the options).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/database/database.h"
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
struct SynthOptions : StreamOptions {
  SynthMode mode = SynthMode::Random;
  std::string clip;              // start clip (random, plan: the first step's clip if empty; base: required)
  int start_frame = 0;
  // Length of the output in seconds, in (0, kMaxSynthSeconds]. random, steer: exactly this;
  // base: the clip from start_frame to its end, cut at this; plan: the plan and then its last
  // clip to its end, cut at this; path (and match along a path): at most this, and 0 means as long
  // as the path needs.
  double seconds = 10;
  std::uint64_t seed = 1;
  std::vector<PlanStep> plan;
  double min_probability = 0;    // raise the database's threshold (0: as built)
  double min_segment = 0.5, mean_segment = 1.0;  // seconds (random walks)
  // A walk that reaches a dead end anyway (an unpruned database) stops there (crop) or holds its
  // last frame for the rest of `seconds`.
  bool crop = true;
  // Path following: a polyline on the ground (x, z in metres; the motion starts at its first
  // point, facing along it). A beam search over the graph looks `lookahead` seconds ahead in
  // steps of `step` seconds, minimizing the root's squared distance to the path while rewarding
  // progress along it, and commits one step at a time. Ends at the path's end, or after
  // `seconds` when that is not 0.
  std::vector<std::array<double, 2>> path;
  double step = 0.33, lookahead = 1.33;
  int beam = 32;
  double progress_weight = 1.0;  // reward per metre of progress, against squared metres of deviation per frame
  // Heading correction while following a path: toward the path point `carrot` metres ahead, at
  // most `path_correction` degrees per second (0: the search alone).
  // Branch once per action (database/actions.h: options grouped by the pose clusters they lead
  // through) instead of once per transition (the 8 most probable). Half the planning time, but
  // paths are followed less closely (on Bandai: a 6 m square becomes too tight, 0.61 m RMS
  // against 0.065): pose clusters do not tell where an option leads on the ground. Off by default.
  bool search_actions = false;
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
};

struct UsedTransition {
  int output_frame = 0;          // first output frame of the new segment
  std::string from_clip, to_clip;
  int from_frame = 0, to_frame = 0;
  double probability = 0;
  double discontinuity = 0;      // see SynthReport
};

// Quality of a synthesized motion. discontinuity: per transition, the largest joint angular
// acceleration change at the join (the two frames whose accelerations span the cut) over the 99th
// percentile of that quantity (same two-frame statistic) inside the two source clips joined (1.0 = no worse than those captures themselves: a
// run is judged against runs, not against the calmer walks; the whole database's figure is in
// discontinuity_p99_capture for reference). Foot skate: mean and
// worst horizontal speed of a foot while the source frame has it in contact, cm per frame.
struct SynthReport {
  std::vector<UsedTransition> transitions;
  double discontinuity_max = 0, discontinuity_p99_capture = 0;
  double foot_skate_mean_cm = 0, foot_skate_max_cm = 0;
  int contact_frames = 0;
  bool cropped = false;          // a dead end ended the motion early
  // Path following: the root's distance to the path (metres), whether it reached the end.
  double path_rms_m = 0, path_max_m = 0, path_length_m = 0;
  bool path_completed = false;
  // The motion could not follow the path closely (RMS above 0.3 m, or the end not reached): the
  // output is the best the search found; a path too tight for the database's turns.
  bool path_too_tight = false;
  double planning_seconds = 0;
  // Steering: per command, the seconds until the travel heading (the root's displacement over the
  // last 1/3 s) stays within 15 degrees of the request (the rest of the command's time if never);
  // the mean heading error once settled; the wall time of one step.
  std::vector<double> steer_settle_s;
  double steer_heading_error_deg = 0, steer_step_ms_mean = 0, steer_step_ms_max = 0;
  double switches_per_second = 0;  // steering's transitions, matching's switches
  // Matching: searches made and their wall time (micro-seconds).
  long long match_searches = 0;
  double match_query_us_mean = 0, match_query_us_p99 = 0, match_query_us_max = 0;
  double seconds_taken = 0;      // wall time of the synthesis
};

struct SynthResult {
  Clip clip;                     // on the database's skeleton
  std::vector<int> source_row;   // per output frame: the database row it was cut from
  SynthReport report;
};

Result<SynthResult> synthesize(const MotionDatabase& db, const SynthOptions& options);

// The 99th percentile, over every frame of the database's clips, of the largest joint angular
// acceleration change (rad/s^2): the scale of the discontinuity score. About 10 ms on 40k frames.
double capture_p99_angular_acceleration(const MotionDatabase& db);
// Fills the report's discontinuities (for its transitions) and foot skate for `clip`, whose frame k
// was cut from database row rows[k].
void measure_quality(const MotionDatabase& db, const Clip& clip, std::span<const int> rows, SynthReport& report);

// Test paths by name (metres, starting at the origin heading +Z): "line:L" (straight, L long),
// "circle:R" (one turn to the left), "s:L" (an S-curve L long, 2 m wide), "square:S" (side S,
// four 90-degree left corners).
Result<std::vector<std::array<double, 2>>> path_shape(const std::string& name);

// JSON text of a report (for --report files).
std::string report_json(const SynthReport& report, const SynthOptions& options, double frame_time);

}  // namespace segue
