#pragma once
// An immutable skeleton: flat parallel arrays, every joint's parent listed before it (so forward
// kinematics is one forward loop). Built and validated by SkeletonBuilder.
//
// Rest frames: every joint's rest orientation is the identity; `offset(j)` is the joint's rest
// translation in its parent's frame (BVH OFFSET), in the source's length unit.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "segue/base/error.h"
#include "segue/math/vec3.h"
#include "segue/skeleton/channels.h"

namespace segue {

struct EndSite {
  int parent = -1;  // joint the end site hangs from
  Vec3 offset;      // in the parent's frame
  // Number of joints declared before this end site in the source file (for faithful writing).
  int slot = 0;
};

class Skeleton {
 public:
  Skeleton() = default;

  int num_joints() const { return static_cast<int>(names_.size()); }
  int num_end_sites() const { return static_cast<int>(end_sites_.size()); }
  const std::string& name(int j) const { return names_[j]; }
  int parent(int j) const { return parents_[j]; }
  Vec3 offset(int j) const { return offsets_[j]; }
  const ChannelLayout& layout(int j) const { return layouts_[j]; }

  std::span<const std::string> names() const { return names_; }
  std::span<const int> parents() const { return parents_; }
  std::span<const Vec3> offsets() const { return offsets_; }
  std::span<const ChannelLayout> layouts() const { return layouts_; }
  std::span<const EndSite> end_sites() const { return end_sites_; }

  // Index of the first joint named `name`, or -1.
  int find(std::string_view name) const;
  // Total channel count of the layouts (a BVH frame's value count).
  int num_channels() const;
  // 16 hex digits, equal for skeletons with the same joint names and parent structure (and end
  // sites), whatever their offsets and channels.
  std::string signature() const;

 private:
  friend class SkeletonBuilder;
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<Vec3> offsets_;
  std::vector<ChannelLayout> layouts_;
  std::vector<EndSite> end_sites_;
};

// World positions of every joint in the rest pose (all rotations the identity: offsets add up).
std::vector<Vec3> rest_positions(const Skeleton& s);

class SkeletonBuilder {
 public:
  // Returns the new joint's index. `parent` is -1 for a root.
  int add_joint(std::string name, int parent, Vec3 offset, ChannelLayout layout = {});
  // `slot` = joints declared before it in the file; -1 means "after the joints added so far".
  void add_end_site(int parent, Vec3 offset, int slot = -1);
  int num_joints() const { return static_cast<int>(s_.names_.size()); }
  // Checks parent-before-child and at least one joint; the builder is left empty.
  Result<Skeleton> build();

 private:
  Skeleton s_;
};

}  // namespace segue
