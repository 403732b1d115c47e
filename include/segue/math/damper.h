#pragma once
// Half-lives as rates (Holden, "Spring-It-On"): every smoothing in segue is given by the time it
// takes to get halfway, in seconds, and turned into a rate here, with one floor for tiny values.
#include <algorithm>
#include <cmath>

namespace segue {

inline constexpr double kMinHalfLife = 1e-4;  // seconds: below this a half-life is "at once"

// y of a critically damped spring x'' = -2y x' - y^2 x, whose offset halves in about `half_life`
// (y = 2 ln 2 / half_life; Holden's damping is 2y).
inline double halflife_to_spring(double half_life) { return 2 * std::log(2.0) / std::max(kMinHalfLife, half_life); }
// lambda of an exponential decay exp(-lambda t) that halves in exactly `half_life`.
inline double halflife_to_decay(double half_life) { return std::log(2.0) / std::max(kMinHalfLife, half_life); }

}  // namespace segue
