#pragma once
// What the 2003 thesis's graphing wizard showed, as data for charts (plot/svg_chart.h, the viewer):
// transitions per frame of a clip, the jumps between two clips, joint rotation curves, and the
// clip-by-clip transition matrix (database/database.h: transition_matrix).
#include <array>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/database/database.h"
#include "segue/math/euler.h"

namespace segue {

// Per frame of clip `clip`: how many transitions leave it with probability >= min_probability
// (only those into other clips when `other_clips_only`).
std::vector<int> transitions_per_frame(const MotionDatabase& db, int clip, double min_probability, bool other_clips_only = false);

struct Jump {
  int from_frame = 0, to_frame = 0;  // frame of the source clip, frame of the target clip
  double probability = 0;
};
// Transitions from clip a into clip b ("main transition jumps" when a != b).
std::vector<Jump> jumps_between(const MotionDatabase& db, int a, int b, double min_probability);

// Euler angles (degrees, continuous over time: no +-180 flips) of `joint`'s local rotation in
// `order`, per frame.
std::array<std::vector<double>, 3> joint_curves(const Clip& clip, int joint, EulerOrder order);

}  // namespace segue
