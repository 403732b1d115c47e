#pragma once
// Built-in sample motions: procedural locomotion on a 21-joint humanoid (cm, Y up, facing +Z,
// left = +X), so that segue runs and tests with no outside data. Feet plant for real: during
// stance a foot's world position and heading are held fixed and the legs reach them with
// two-bone IK; the pelvis follows an inverted-pendulum (walk) or spring-mass (run) height curve.
#include <string>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

enum class Gait : std::uint8_t { Idle, Walk, Run };

struct LocomotionSpec {
  std::string name;  // file stem, e.g. "walk"
  Gait gait = Gait::Walk;
  double speed = 110;    // cm/s along the heading
  double turn_rate = 0;  // rad/s about +Y; positive turns left
  double seconds = 8;
};

// walk, run, walk_turn_left, walk_turn_right, idle.
std::vector<LocomotionSpec> builtin_sample_specs();
Skeleton sample_humanoid();
// `skeleton` must be sample_humanoid(); `fps` > 0.
Clip generate_locomotion(const Skeleton& skeleton, const LocomotionSpec& spec, double fps = 30.0);

// Per frame and foot (0 = left, 1 = right): whether the generator held the foot planted.
std::vector<std::array<bool, 2>> locomotion_contacts(const LocomotionSpec& spec, double fps, int num_frames);

}  // namespace segue
