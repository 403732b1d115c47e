#pragma once
// Foot contacts: which feet are planted on each frame. One rule, used by the motion database's
// contacts pruning, synthesis's foot locking and the viewer's markers alike.
//
// A foot is in contact when it is within `height` of the clip's lowest foot height and its
// horizontal speed is under `speed`; each foot's bit is then median-filtered over 5 frames.
// The thresholds scale with the leg (contact_thresholds), so any file's units and body size
// give the same contacts.
#include <cstdint>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct ContactThresholds {
  double height = 0;  // length units above the clip's lowest foot height
  double speed = 0;   // length units per second, horizontal
};

// Rest length of the leg ending at `foot`: its shin (the foot's offset) plus its thigh (the
// shin's offset); 0 when the foot has no grandparent.
double leg_length(const Skeleton& skeleton, int foot);

// The thresholds for a leg of `leg` length units: 5% of it above the ground, half of it per second.
ContactThresholds contact_thresholds(double leg);

// Per frame, bit 0 for the left foot and bit 1 for the right. O(frames x joints) (one FK per frame).
std::vector<std::uint8_t> foot_contacts(const Skeleton& skeleton, const Clip& clip, int left_foot, int right_foot, ContactThresholds thresholds);

// foot_contacts with contact_thresholds(leg_length(skeleton, left_foot)); all zero when either
// foot is missing (< 0) or the leg has no length.
std::vector<std::uint8_t> foot_contacts(const Skeleton& skeleton, const Clip& clip, int left_foot, int right_foot);

}  // namespace segue
