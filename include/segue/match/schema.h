#pragma once
// The feature schema of motion matching: which channels describe a database frame, each with its
// weight. A frame's feature vector is the channels' values in order, each in the character's frame
// at that frame: origin at the root projected on the ground, +Z along its heading (heading_of the
// root rotation, clip/heading.h), +X to its left (as a character built by segue faces +Z with
// its left toward +X, docs/conventions.md); heights stay absolute.
//
//   position            a joint's position (3 values, length units)
//   velocity            a joint's velocity (3 values, length units per second; central difference)
//   trajectory_position the root's ground position `times` seconds away (2 values each: x, z; a
//                       negative time looks back; past a clip's end the last step goes on straight)
//   trajectory_direction the facing `times` seconds away as a unit vector (2 values each)
//
// Each channel is normalized by its spread over the database (the mean of its values' standard
// deviations, as Holden's Motion-Matching demo scales its features) and multiplied by its weight,
// so a weight says how much the channel counts, whatever its units. The default is that demo's
// schema, both feet's positions (0.75) and velocities (1), the hips' velocity (1), the future
// trajectory's positions and facing (1.5) at 1/3, 2/3 and 1 s, 27 values, with the trajectory's
// positions weighted 2 instead of 1: at 1, the pose terms of running frames outweighed the
// trajectory and a run asked to walk kept running (bench_match; docs/design_figures.md).
//
// JSON (segue build --match-schema FILE, segue match-features DB --schema FILE):
//   {"channels": [{"kind": "position", "joint": "LeftFoot", "weight": 0.75},
//                 {"kind": "trajectory_position", "times": [0.333, 0.667, 1.0], "weight": 1}, ...]}
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "segue/base/error.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

enum class ChannelKind { Position, Velocity, TrajectoryPosition, TrajectoryDirection };

struct MatchChannel {
  ChannelKind kind = ChannelKind::Position;
  std::string joint;          // position, velocity: a joint of the database's skeleton
  std::vector<double> times;  // trajectory channels: seconds from the frame, in [-10, 10]
  double weight = 1;          // >= 0
  int values() const;         // how many numbers the channel adds
  bool is_trajectory() const { return kind == ChannelKind::TrajectoryPosition || kind == ChannelKind::TrajectoryDirection; }
};

struct MatchSchema {
  std::vector<MatchChannel> channels;
  int values() const;
  bool operator==(const MatchSchema&) const = default;
};
bool operator==(const MatchChannel& a, const MatchChannel& b);

MatchSchema default_match_schema();
const char* channel_kind_name(ChannelKind kind);
// A short label: "position LeftFoot", "trajectory_direction 0.33,0.67,1".
std::string channel_label(const MatchChannel& channel);

nlohmann::json schema_to_json(const MatchSchema& schema);
// Unknown keys or kinds, missing joints or times, weights < 0, times out of range, no channels,
// more than 256 values: errors naming `source`.
Result<MatchSchema> schema_from_json(const nlohmann::json& j, const std::string& source);
// From a file's text; a syntax error gives line and column.
Result<MatchSchema> schema_from_text(std::string_view text, const std::string& file);

// The schema's joints as indices into `skeleton`, in channel order (-1 for trajectory channels).
// Error: a joint the skeleton does not have (naming the closest ones).
Result<std::vector<int>> schema_joints(const MatchSchema& schema, const Skeleton& skeleton);

}  // namespace segue
