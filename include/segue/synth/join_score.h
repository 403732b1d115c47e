#pragma once
// The discontinuity score of a join (the quality report's, synthesizer.h), and what synthesis
// needs to keep every join under a limit before it makes it.
//
// A join at output frame k (the first frame of the new segment) is scored by the largest joint
// angular acceleration change (rad/s^2) of the output at frames k-1 and k (each the change of a
// joint's local angular velocity, the root's world one, between consecutive frames), over the
// 99th percentile of the same two-frame statistic inside the two source clips joined (1.0: as
// abrupt as those captures' own 1% most abrupt moments). The output is taken after the join's
// offsets and foot locking, so the score is what a viewer sees.
//
// Cost: a clip's statistic is O(frames x joints), made the first time the clip is asked about
// (so a synthesis touching ten clips of a large database reads ten); a pair's scale is then a
// walk over the top 1% of both (cached).
#include <map>
#include <mutex>
#include <span>
#include <utility>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/database/database.h"
#include "segue/math/quat.h"

namespace segue {

// Per output frame f (1..n-2; 0 at both ends) the largest over joints of |w(f+1) - w(f)| / dt, w
// the angular velocity (rad/s) of each joint's local rotation (the root's world rotation).
std::vector<double> max_angular_acceleration(const Clip& clip);

// The same for the middle of three consecutive frames' rotations (frames x joints each).
double max_angular_acceleration(std::span<const Quat> before, std::span<const Quat> at, std::span<const Quat> after, double frame_time);

// The scales of join scores over a database's clips. Safe to share between threads.
class JoinScale {
 public:
  explicit JoinScale(const MotionDatabase& db) : db_(&db), windows_(db.clips.size()), made_(db.clips.size(), 0) {}
  // The 99th percentile of both clips' two-frame statistic (rad/s^2; 0 for clips under 4 frames).
  double pair(int clip_a, int clip_b) const;
  // The 99th percentile over every clip (the report's discontinuity_p99_capture). Reads them all.
  double capture() const;

 private:
  const std::vector<double>& windows(int clip) const;  // sorted ascending
  const MotionDatabase* db_;
  mutable std::mutex mutex_;
  mutable std::vector<std::vector<double>> windows_;
  mutable std::vector<char> made_;
  mutable std::map<std::pair<int, int>, double> pairs_;
};

}  // namespace segue
