#include "segue/synth/stream.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "segue/base/assert.h"
#include "segue/clip/fk.h"
#include "segue/clip/ik.h"
#include "segue/clip/units.h"
#include "segue/math/damper.h"

namespace segue {

namespace {
// Critically damped decay of an offset x0 with velocity v0 (Holden's inertialization).
Vec3 decay(const Vec3& x0, const Vec3& v0, double y, double t) { return (x0 + (v0 + x0 * y) * t) * std::exp(-y * t); }
}  // namespace

MotionStream::MotionStream(const MotionDatabase& db, const StreamOptions& o) : MotionStream(DatabaseRows(db), o) {}

MotionStream::MotionStream(const DatabaseRows& rows, const StreamOptions& o) : MotionStream(rows, rows.db(), o) {}

MotionStream::MotionStream(const DatabaseRows& rows, const MotionDatabase& db, const StreamOptions& o)
    : rows_(rows),
      o_(o),
      J_(db.skeleton.num_joints()),
      dt_(db.clips.empty() ? 1.0 / 30 : db.clips.front().frame_time()),
      y_(halflife_to_spring(o.half_life)),
      off_x_(static_cast<std::size_t>(J_)),
      off_v_(static_cast<std::size_t>(J_)),
      frame_(J_, 1, dt_),
      wr_(static_cast<std::size_t>(J_)),
      wp_(static_cast<std::size_t>(J_)),
      scale_(std::make_shared<const JoinScale>(db)) {
  unlock_units_ = o.unlock_radius > 0 ? o.unlock_radius / standard_metres_per_unit(db.skeleton) : 0;
  const int lf = db.skeleton.find("LeftFoot"), rf = db.skeleton.find("RightFoot");
  if (o_.lock_feet && lf >= 0 && rf >= 0 && !db.contacts.empty()) {
    const int feet[2] = {lf, rf};
    for (int s = 0; s < 2; ++s) {
      const int knee = db.skeleton.parent(feet[s]);
      const int hip = knee >= 0 ? db.skeleton.parent(knee) : -1;
      if (hip < 0) return;  // no leg chain: feet stay as they are
      feet_[s] = feet[s];
      knee_[s] = knee;
      hip_[s] = hip;
    }
  }
}

MotionStream::Pose MotionStream::pose(int row, const Ground& m) const {
  const Clip& c = rows_.clip(row);
  const int f = rows_.frame(row);
  Pose p;
  p.r.assign(c.rotations(f).begin(), c.rotations(f).end());
  p.r[0] = quat_normalize(quat_from_axis_index(1, m.yaw) * p.r[0]);
  p.root = apply(m, c.translation(f, 0));
  return p;
}

MotionStream::Pose MotionStream::pose_after(int row, const Ground& m) const {
  if (rows_.next_in_clip(row)) return pose(row + 1, m);
  Pose p = pose(row, m);
  const Ground g = compose(m, rows_.ground_after(row));
  p.root = Vec3{g.x, p.root.y, g.z};
  return p;
}

void MotionStream::start(int row, const Ground& placement) {
  SEGUE_ASSERT(row >= 0 && row < rows_.db().info.frames, "row out of range");
  row_ = row;
  m_ = placement;
  std::fill(off_x_.begin(), off_x_.end(), Vec3{});
  std::fill(off_v_.begin(), off_v_.end(), Vec3{});
  root_x_ = root_v_ = Vec3{};
  tau_ = 0;
  fade_left_ = 0;
  locked_[0] = locked_[1] = false;
  releasing_[0] = releasing_[1] = false;
  unlocked_[0] = unlocked_[1] = false;
  emitted_ = 0;
  emit(pose(row, m_));
}

void MotionStream::push(int r) {
  SEGUE_ASSERT(row_ >= 0 && r >= 0 && r < rows_.db().info.frames, "push before start, or row out of range");
  const int i = row_;
  const bool jumped = r != i + 1 || !rows_.next_in_clip(i);
  if (jumped) {
    const Ground m_old = m_;
    m_ = rows_.jump(m_old, i, r);
    if (o_.join == JoinMethod::Inertialize) {
      // The source's next frame with the current offsets, against the target's.
      Pose s = pose_after(i, m_old);
      for (int j = 0; j < J_; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        s.r[uj] = quat_normalize(quat_from_rotvec(decay(off_x_[uj], off_v_[uj], y_, tau_ + dt_)) * s.r[uj]);
      }
      s.root = s.root + decay(root_x_, root_v_, y_, tau_ + dt_);
      const Pose t0 = pose(r, m_);
      const Pose t1 = rows_.next_in_clip(r) ? pose(r + 1, m_) : t0;
      for (int j = 0; j < J_; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        off_x_[uj] = quat_to_rotvec(s.r[uj] * quat_conj(t0.r[uj]));
        const Vec3 vs = quat_to_rotvec(s.r[uj] * quat_conj(prev_.r[uj])) / dt_, vt = quat_to_rotvec(t1.r[uj] * quat_conj(t0.r[uj])) / dt_;
        off_v_[uj] = vs - vt;
      }
      root_x_ = s.root - t0.root;
      root_v_ = (s.root - prev_.root) / dt_ - (t1.root - t0.root) / dt_;
      tau_ = 0;
    } else if (rows_.clip_of(i) != rows_.clip_of(r) && o_.in_between > 0) {
      fade_left_ = o_.in_between;
      fade_row_ = i;
      fade_m_ = m_old;
    }
  } else {
    tau_ += dt_;
  }
  row_ = r;
  Pose p = pose(r, m_);
  if (o_.join == JoinMethod::Inertialize) {
    for (int j = 0; j < J_; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      p.r[uj] = quat_normalize(quat_from_rotvec(decay(off_x_[uj], off_v_[uj], y_, tau_)) * p.r[uj]);
    }
    p.root = p.root + decay(root_x_, root_v_, y_, tau_);
  } else if (fade_left_ > 0) {
    // The old segment's continuation (held at its clip's end), blended toward the new one.
    const int step = o_.in_between - fade_left_ + 1;
    int cont = fade_row_;
    for (int s = 0; s < step && rows_.next_in_clip(cont); ++s) ++cont;
    const Pose a = pose(cont, fade_m_);
    const double w = static_cast<double>(step) / (o_.in_between + 1);
    for (int j = 0; j < J_; ++j) p.r[j] = quat_slerp(a.r[j], p.r[j], w);
    p.root = a.root * (1 - w) + p.root * w;
    --fade_left_;
  }
  emit(std::move(p));
}

void MotionStream::emit(Pose p) {
  const Clip& c = rows_.clip(row_);
  const int f = rows_.frame(row_);
  for (int j = 0; j < J_; ++j) {
    frame_.rotation(0, j) = p.r[j];
    frame_.translation(0, j) = j == 0 ? p.root : c.translation(f, j);
  }
  prev_ = std::move(p);
  if (feet_[0] >= 0) lock_feet();
  std::swap(older_, last_);
  last_.assign(frame_.rotations(0).begin(), frame_.rotations(0).end());
  ++emitted_;
}

double MotionStream::lock_strain(int row) const {
  SEGUE_ASSERT(row_ >= 0 && row >= 0 && row < rows_.db().info.frames, "lock_strain before start, or row out of range");
  if (feet_[0] < 0 || unlock_units_ <= 0) return 0;
  const bool jumped = row != row_ + 1 || !rows_.next_in_clip(row_);
  const Pose p = pose(row, jumped ? rows_.jump(m_, row_, row) : m_);
  const Clip& c = rows_.clip(row);
  const int f = rows_.frame(row);
  std::vector<Vec3> t(static_cast<std::size_t>(J_));
  for (int j = 0; j < J_; ++j) t[static_cast<std::size_t>(j)] = j == 0 ? p.root : c.translation(f, j);
  std::vector<Quat> wr(static_cast<std::size_t>(J_));
  std::vector<Vec3> wp(static_cast<std::size_t>(J_));
  fk_frame(rows_.db().skeleton, p.r, t, wr, wp);
  // Feet in contact in the target frame or within the join's first frames (a contact that begins
  // while the offsets decay locks short of where the motion then takes the foot).
  unsigned bits = 0;
  for (int q = row, k = 0; k <= kStrainFrames; ++k, ++q) {
    bits |= rows_.db().contacts[q];
    if (!rows_.next_in_clip(q)) break;
  }
  double worst = 0;
  for (int s = 0; s < 2; ++s) {
    if (!((bits >> s) & 1) || (unlocked_[s] && !locked_[s])) continue;
    // Locked: held where it is; about to lock: where the output's foot is now (the join's
    // offsets keep the first frames near it).
    const Vec3 held = locked_[s] ? lock_[s] : placed_[s];
    const Vec3 foot = wp[static_cast<std::size_t>(feet_[s])];
    worst = std::max(worst, std::hypot(held.x - foot.x, held.z - foot.z) / unlock_units_);
  }
  return worst;
}

double MotionStream::join_score(int row, const Between& between) const {
  SEGUE_ASSERT(row_ >= 0 && row >= 0 && row < rows_.db().info.frames, "join_score before start, or row out of range");
  if (!rows_.next_in_clip(row)) return std::numeric_limits<double>::infinity();
  MotionStream s = *this;
  s.push(row);
  // The report's frames: k-1 (older, last, k) when the output has two frames before the join,
  // and k (last, k, k+1).
  double worst = 0;
  if (emitted_ >= 2) worst = max_angular_acceleration(older_, last_, s.last_, dt_);
  if (between) s.adjust_placement(between(s));
  s.push(row + 1);
  worst = std::max(worst, max_angular_acceleration(last_, s.older_, s.last_, dt_));
  const double scale = scale_->pair(rows_.clip_of(row_), rows_.clip_of(row));
  return scale > 0 ? worst / scale : 0;
}

bool MotionStream::join_allowed(int row, const Between& between) const { return o_.max_join_score <= 0 || join_score(row, between) <= o_.max_join_score; }

void MotionStream::lock_feet() {
  const Skeleton& sk = rows_.db().skeleton;
  fk_frame(sk, frame_.rotations(0), frame_.translations(0), wr_, wp_);
  const auto bits = rows_.db().contacts[row_];
  const double y = halflife_to_spring(o_.release_half_life);
  for (int s = 0; s < 2; ++s) {
    const Vec3 here = wp_[feet_[s]];
    Vec3 goal = here;
    const auto released = [&] { return here + decay(rel_x_[s], rel_v_[s], y, rel_t_[s]); };
    const bool contact = ((bits >> s) & 1) != 0;
    if (!contact) unlocked_[s] = false;
    const double dx = lock_[s].x - here.x, dz = lock_[s].z - here.z;
    const bool too_far = locked_[s] && unlock_units_ > 0 && dx * dx + dz * dz > unlock_units_ * unlock_units_;
    if (too_far) unlocked_[s] = true;
    if (contact && !unlocked_[s]) {
      if (!locked_[s]) lock_[s] = releasing_[s] ? released() : here;
      locked_[s] = true;
      releasing_[s] = false;
      goal = lock_[s];
    } else if (locked_[s]) {
      // The goal stood still and the motion's foot moves on: the offset starts at their
      // difference, with the opposite of the foot's velocity.
      locked_[s] = false;
      releasing_[s] = true;
      rel_x_[s] = Vec3{lock_[s].x - here.x, 0, lock_[s].z - here.z};
      rel_v_[s] = Vec3{here_prev_[s].x - here.x, 0, here_prev_[s].z - here.z} / dt_;
      rel_t_[s] = 0;
    }
    if (releasing_[s]) {
      goal = released();
      rel_t_[s] += dt_;
      if (rel_t_[s] > 8 * o_.release_half_life) releasing_[s] = false;  // under 0.02% of the offset left
    }
    goal.y = here.y;
    here_prev_[s] = here;
    placed_[s] = goal;
    // The legs are separate branches: one forward pass serves both.
    if (length(goal - here) > 0) two_bone_ik(sk, frame_, 0, hip_[s], knee_[s], feet_[s], goal, wr_, wp_);
  }
}

void MotionStream::copy_to(Clip& clip, int frame) const {
  std::copy(frame_.rotations(0).begin(), frame_.rotations(0).end(), clip.rotations(frame).begin());
  std::copy(frame_.translations(0).begin(), frame_.translations(0).end(), clip.translations(frame).begin());
}

}  // namespace segue
