#pragma once
// Length units and body size: the one place where segue guesses what a file's lengths mean.
//
// Motion files carry no unit (BVH, ASF/AMC) or one that exporters get wrong, so two questions are
// answered from the skeleton's rest pose alone:
//   - what unit is this file in? (guess_metres_per_unit: for drawing and exporting in metres)
//   - how big is this body?      (standard_metres_per_unit: for thresholds that must mean the same
//                                 on every file and body size: frame distances, path and steering
//                                 errors, foot skate)
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

// The standard body height, metres: every body is measured as if it were this tall.
inline constexpr double kStandardBodyHeight = 1.7;

// Height of the rest pose (lowest to highest joint or end site), in the file's length units; 0 for
// a flat or empty skeleton.
double rest_height(const Skeleton& skeleton);

// Metres per length unit that scale the rest height to kStandardBodyHeight (1 when the height is 0).
double standard_metres_per_unit(const Skeleton& skeleton);

// The file's own unit, metres per length unit: the first of metres, centimetres, inches,
// decimetres and millimetres in which the rest height is a person's (1.0 to 2.4 m); otherwise
// (a giant, a crab, a hand) the scale that makes it kStandardBodyHeight.
double guess_metres_per_unit(const Skeleton& skeleton);

// The height the body stands at in a motion: the median, over up to 9 frames spread over the
// clip, of the vertical extent of its joints and end sites; the rest height when the clip has no
// frames. Unlike rest_height it is right for rigs whose rest pose lies along one axis (Bandai's
// bones all rest along +X). O(9 frames x joints).
double standing_height(const Skeleton& skeleton, const Clip& clip);
// guess_metres_per_unit's rule applied to a height in the file's units.
double metres_per_unit_of_height(double height);

}  // namespace segue
