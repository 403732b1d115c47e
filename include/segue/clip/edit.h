#pragma once
// Whole-clip edits: time ranges, resampling, uniform scaling. Each returns a new clip.
#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

// Frames [first, last) of `clip`; the caller clamps the range (first <= last <= num_frames).
Clip clip_slice(const Clip& clip, int first, int last);

// Resample to `frame_time` seconds per frame over the same time span: rotations by slerp,
// translations linearly, between the two source frames around each new sample time.
Clip clip_resample(const Clip& clip, double frame_time);

// Multiply every length (skeleton offsets, end sites and translations) by `s`.
Skeleton skeleton_scaled(const Skeleton& skeleton, double s);
void clip_scale(Clip& clip, double s);

}  // namespace segue
