#pragma once
// A clip: frames x joints arrays of local rotations and translations, contiguous, frame-major
// (all joints of frame 0, then frame 1 ...). Translations are the joints' full local translations
// (a joint without animated translation repeats its skeleton offset), so FK needs no skeleton
// offsets. Units: the skeleton's length unit; time in seconds.
#include <span>
#include <vector>

#include "segue/base/assert.h"
#include "segue/base/big_buffer.h"
#include "segue/math/quat.h"

namespace segue {

class Clip {
 public:
  Clip() = default;
  Clip(int num_joints, int num_frames, double frame_time);

  int num_joints() const { return num_joints_; }
  int num_frames() const { return num_frames_; }
  double frame_time() const { return frame_time_; }
  void set_frame_time(double t) { frame_time_ = t; }
  // Time from the first to the last frame: (num_frames - 1) * frame_time, 0 for < 2 frames.
  double duration() const { return num_frames_ > 1 ? (num_frames_ - 1) * frame_time_ : 0.0; }

  std::span<Quat> rotations(int frame) { return {rot_.data() + index(frame, 0), static_cast<std::size_t>(num_joints_)}; }
  std::span<const Quat> rotations(int frame) const { return {rot_.data() + index(frame, 0), static_cast<std::size_t>(num_joints_)}; }
  std::span<Vec3> translations(int frame) { return {pos_.data() + index(frame, 0), static_cast<std::size_t>(num_joints_)}; }
  std::span<const Vec3> translations(int frame) const { return {pos_.data() + index(frame, 0), static_cast<std::size_t>(num_joints_)}; }
  Quat& rotation(int frame, int joint) { return rot_[index(frame, joint)]; }
  const Quat& rotation(int frame, int joint) const { return rot_[index(frame, joint)]; }
  Vec3& translation(int frame, int joint) { return pos_[index(frame, joint)]; }
  const Vec3& translation(int frame, int joint) const { return pos_[index(frame, joint)]; }

  // Bytes held by the frame arrays.
  std::size_t byte_size() const { return rot_.size() * sizeof(Quat) + pos_.size() * sizeof(Vec3); }

 private:
  std::size_t index(int frame, int joint) const {
    SEGUE_ASSERT(frame >= 0 && frame < num_frames_ && joint >= 0 && joint < num_joints_, "clip index out of range");
    return static_cast<std::size_t>(frame) * static_cast<std::size_t>(num_joints_) + static_cast<std::size_t>(joint);
  }
  int num_joints_ = 0;
  int num_frames_ = 0;
  double frame_time_ = 1.0 / 30.0;
  BigVector<Quat> rot_;
  BigVector<Vec3> pos_;
};

}  // namespace segue
