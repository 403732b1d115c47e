#pragma once
// The files a user gives synthesis: a plan of chosen transitions (JSON), a path (JSON) and a
// steering script (text). Each reader takes the file's text and its name for messages; errors
// give line and column. Sizes and values are bounded here, before any work: at most
// kMaxInputItems steps, points or commands; numbers finite; frames whole and in [0, 2^31);
// path points within 100 km of the origin; steering within a day and at most 20 m/s.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "segue/base/error.h"
#include "segue/synth/options.h"

namespace segue {

inline constexpr std::size_t kMaxInputItems = 100000;

// {"transitions": [{"from_clip": "walk", "from_frame": 30, "to_clip": "run", "to_frame": 12}, ...]}
Result<std::vector<PlanStep>> parse_plan(std::string_view text, const std::string& file);
// {"points": [[x, z], ...]} in metres; at least two points.
Result<std::vector<std::array<double, 2>>> parse_path(std::string_view text, const std::string& file);
// How segments join, as `segue synth --blend` and the Python module take it: "inertialize", or
// "frames:N" (N in-between frames cross-faded, 0..120). Sets join and in_between.
Status parse_join(std::string_view spec, StreamOptions& options);
// Lines "TIME DIRECTION_DEG SPEED" (seconds; degrees, 0 = +Z, 90 = +X; m/s), '#' comments;
// times must not decrease. Directions come back in radians.
Result<std::vector<SynthOptions::SteerCommand>> parse_steer_script(std::string_view text, const std::string& file);

}  // namespace segue
