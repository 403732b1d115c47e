#pragma once
// A stream of output frames, one source row at a time: the part of synthesis that turns a
// sequence of database rows into motion. Each jump re-places the new segment on the ground
// (synth/ground.h) and is joined by inertialization (Holden: the offset between where the old
// segment was going and where the new one starts decays critically damped with `half_life`) or
// by the 2003 thesis's in-between frames (a slerp cross-fade from the old segment's continuation, only
// between different clips). Optionally planted feet are locked with two-bone IK.
//
// Cost per frame: O(joints) for the join plus one forward-kinematics pass when feet are locked.
// The batch modes (synthesizer.h), steering (steering.h) and the viewer all drive this.
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/database/database.h"
#include "segue/synth/ground.h"
#include "segue/synth/join_score.h"

namespace segue {

enum class JoinMethod { Inertialize, InBetween };

struct StreamOptions {
  JoinMethod join = JoinMethod::Inertialize;
  double half_life = 0.1;  // seconds: offsets halve in this time
  int in_between = 8;      // frames of cross-fade (InBetween, only between different clips)
  // Foot locking: while the source frame has a foot in contact, two-bone IK holds it where the
  // contact began (through joins too), on the ground plane only: its height follows the motion, so
  // a heel lifting before the contact ends lifts the foot (holding the height too bent the knee
  // against the lift and raised join scores by 30%). On release the offset from the motion's foot
  // decays critically damped with `release_half_life`, starting from its velocity, so the foot's
  // path stays smooth; a contact that begins during a release locks where the foot then is.
  // A locked foot further than `unlock_radius` metres (on the ground) from the motion's foot is
  // released early and locks again only at its next contact (Holden's unlock radius): a turn or
  // a jump never drags a leg out straight. 0: only contacts release.
  // On by default in every mode (Lee et al. enforced contacts always; users expect planted feet
  // without asking): --free-feet, fix_feet=False turn it off.
  bool lock_feet = true;
  double release_half_life = 0.1;  // seconds
  double unlock_radius = 0.2;      // metres
  // Joins: the controllers (random walks, path search, steering, matching) refuse a jump whose
  // discontinuity score (synth/join_score.h) would be above this, taking their next choice, and
  // force one only where nothing else may play (a clip's end with every option above it: then
  // the lowest). The report's tail stays within the capture's own 1% (0: no limit).
  double max_join_score = 1.0;
};

class MotionStream {
 public:
  MotionStream(const MotionDatabase& db, const StreamOptions& options);
  // With rows limited by tags (DatabaseRows::limited).
  MotionStream(const DatabaseRows& rows, const StreamOptions& options);
  // Begins (again) at `row`, its clip placed by `placement`.
  void start(int row, const Ground& placement);
  // The next frame: `row` is the current row + 1 (playing on) or any other row (a jump).
  // Asserts that start() was called.
  void push(int row);

  // Moves the current segment on the ground by `delta` (applied after its placement) from the next
  // frame on: steering's bounded heading correction. Small deltas per frame; larger ones jump.
  void adjust_placement(const Ground& delta) { m_ = compose(delta, m_); }

  int row() const { return row_; }
  const Ground& placement() const { return m_; }
  // The current frame's root on the ground, in output coordinates (before join offsets).
  Ground ground() const { return compose(m_, rows_.ground(row_)); }
  // The current output frame (the database's skeleton; root rotation and translation in output space).
  std::span<const Quat> rotations() const { return frame_.rotations(0); }
  std::span<const Vec3> translations() const { return frame_.translations(0); }
  void copy_to(Clip& clip, int frame) const;
  const DatabaseRows& rows() const { return rows_; }

  // What a jump to `row` at the next frame would score (synth/join_score.h), made on a copy of
  // this stream: the jump's frame and the one after it (playing on), `between` (if given) being
  // the placement change the controller applies after a frame (its heading correction). Infinity
  // for a clip's last frame (its next frame would be another jump). Cost: two frames' join and
  // foot locking, a few microseconds.
  using Between = std::function<Ground(const MotionStream&)>;
  double join_score(int row, const Between& between = {}) const;
  // join_score(row) <= max_join_score (always, without a limit).
  bool join_allowed(int row, const Between& between = {}) const;
  double max_join_score() const { return o_.max_join_score; }
  // How far a jump to `row` at the next frame would leave a planted foot from where the target
  // frame puts it, as a share of the unlock radius, for feet in contact in `row`: a locked one
  // from its lock, one about to lock from where the output's foot is now (0: none, or no radius). Above 1, the lock breaks once the join's offsets have decayed and
  // the foot slides to the motion's during the contact: what matching's skate was made of. The
  // target pose without offsets, its placement as the jump makes it; one forward pass.
  double lock_strain(int row) const;
  static constexpr int kStrainFrames = 4;  // lock_strain: contacts this many frames after the target count

 private:
  MotionStream(const DatabaseRows& rows, const MotionDatabase& db, const StreamOptions& options);
  struct Pose {
    std::vector<Quat> r;  // local rotations (root: world)
    Vec3 root;
  };
  Pose pose(int row, const Ground& m) const;
  Pose pose_after(int row, const Ground& m) const;
  void emit(Pose p);
  void lock_feet();

  DatabaseRows rows_;
  StreamOptions o_;
  int J_ = 0;
  double dt_ = 0, y_ = 0;
  int row_ = -1;
  Ground m_;
  // Inertialization: offsets at the last jump and the time since.
  std::vector<Vec3> off_x_, off_v_;
  Vec3 root_x_{}, root_v_{};
  double tau_ = 0;
  // In-between frames.
  int fade_left_ = 0, fade_row_ = -1;
  Ground fade_m_;
  Pose prev_;
  Clip frame_;
  // Feet.
  int feet_[2] = {-1, -1}, knee_[2] = {-1, -1}, hip_[2] = {-1, -1};
  bool locked_[2] = {false, false};
  Vec3 lock_[2];  // the held position (its y is not used)
  bool releasing_[2] = {false, false};
  bool unlocked_[2] = {false, false};  // released by the radius during a contact: no relock until it ends
  double unlock_units_ = 0;            // unlock_radius in length units (0: off)
  Vec3 rel_x_[2], rel_v_[2];           // at the release: goal - motion's foot on the ground plane, and its velocity
  double rel_t_[2] = {0, 0};           // seconds since the release
  Vec3 here_prev_[2];                  // the motion's foot last frame
  Vec3 placed_[2];                     // where the output's foot is (the IK goal; the motion's when free)
  std::vector<Quat> wr_;
  std::vector<Vec3> wp_;
  // The output's last two frames' rotations (last_ is the current frame), for join scores.
  std::vector<Quat> last_, older_;
  int emitted_ = 0;  // frames since start()
  std::shared_ptr<const JoinScale> scale_;
};

}  // namespace segue
