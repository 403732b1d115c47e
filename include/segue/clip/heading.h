#pragma once
// Heading: which way a body faces on the ground. Y is up (docs/conventions.md); a heading is
// radians about +Y, 0 facing +Z, increasing toward +X.
#include "segue/math/quat.h"

namespace segue {

// The heading of a world rotation: the yaw of its +Z axis projected on the ground.
double heading_of(const Quat& world_rotation);

}  // namespace segue
