#include "segue/skeleton/skeleton.h"

#include <cstdio>

namespace segue {

int Skeleton::find(std::string_view name) const {
  for (int j = 0; j < num_joints(); ++j)
    if (names_[j] == name) return j;
  return -1;
}

int Skeleton::num_channels() const {
  int n = 0;
  for (const auto& l : layouts_) n += l.count;
  return n;
}

std::string Skeleton::signature() const {
  // FNV-1a 64 over names, parent indices and end-site parents.
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  };
  for (int j = 0; j < num_joints(); ++j) {
    const auto& n = names_[j];
    mix(n.data(), n.size());
    const std::int32_t p = parents_[j];
    mix(&p, sizeof p);
  }
  for (const auto& e : end_sites_) {
    const std::int32_t p = e.parent;
    mix("E", 1);
    mix(&p, sizeof p);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

int SkeletonBuilder::add_joint(std::string name, int parent, Vec3 offset, ChannelLayout layout) {
  s_.names_.push_back(std::move(name));
  s_.parents_.push_back(parent);
  s_.offsets_.push_back(offset);
  s_.layouts_.push_back(layout);
  return num_joints() - 1;
}

void SkeletonBuilder::add_end_site(int parent, Vec3 offset, int slot) { s_.end_sites_.push_back({parent, offset, slot < 0 ? num_joints() : slot}); }

Result<Skeleton> SkeletonBuilder::build() {
  Skeleton s = std::move(s_);
  s_ = Skeleton{};
  if (s.num_joints() == 0) return Error{"a skeleton needs at least one joint"};
  for (int j = 0; j < s.num_joints(); ++j) {
    const int p = s.parent(j);
    if (p < -1 || p >= j) return Error{"joint '" + s.name(j) + "' has parent index " + std::to_string(p) + ": parents must be listed before their children"};
  }
  int last_slot = 0;
  for (const auto& e : s.end_sites_) {
    if (e.parent < 0 || e.parent >= s.num_joints()) return Error{"an end site has no valid parent joint"};
    if (e.slot <= e.parent || e.slot < last_slot || e.slot > s.num_joints()) return Error{"end sites must follow their parent joint in declaration order"};
    // Every joint declared between the parent and the end site must be inside the parent's
    // subtree, or a writer would have closed the parent's block already.
    for (int k = e.parent + 1; k < e.slot; ++k) {
      int a = s.parent(k);
      while (a > e.parent) a = s.parent(a);
      if (a != e.parent) return Error{"the end site of joint '" + s.name(e.parent) + "' is declared after joints outside its subtree"};
    }
    last_slot = e.slot;
  }
  return s;
}

std::vector<Vec3> rest_positions(const Skeleton& s) {
  std::vector<Vec3> p(static_cast<std::size_t>(s.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) p[j] = (s.parent(j) >= 0 ? p[s.parent(j)] : Vec3{}) + s.offset(j);
  return p;
}

}  // namespace segue
