#include <functional>

#include "segue/io/motion.h"

namespace segue {

namespace {
// First letter applied first: C = R_{o2}(v2) R_{o1}(v1) R_{o0}(v0).
Quat acclaim_axis(EulerOrder order, const std::array<double, 3>& v, bool degrees) {
  const auto ax = euler_axes(order);
  auto rad = [degrees](double a) { return degrees ? deg_to_rad(a) : a; };
  return quat_from_axis_index(ax[2], rad(v[2])) * quat_from_axis_index(ax[1], rad(v[1])) * quat_from_axis_index(ax[0], rad(v[0]));
}
}  // namespace

// Long: the ASF's bones to joints and the AMC's frames to rotations, in one pass over the same
// per-bone tables (axes, Euler order, degrees of freedom).
Result<Motion> motion_from_asf_amc(const AsfSkeleton& asf, const AmcMotion* amc, double frame_time) {
  const auto nb = asf.bones.size();
  // Joint order: root, then bones depth first from the root, children in :bonedata order.
  std::vector<std::vector<int>> children(nb + 1);  // index 0 = root, bone b -> b + 1
  for (std::size_t b = 0; b < nb; ++b) {
    const int p = asf.bones[b].parent;
    if (p < -1) return Error{"bone '" + asf.bones[b].name + "' is not in the hierarchy"};
    children[p + 1].push_back(static_cast<int>(b));
  }
  std::vector<int> joint_of(nb, -1);
  std::vector<int> bone_of;  // joint -> bone (-1 for the root)
  SkeletonBuilder sb;
  sb.add_joint("root", -1, asf.root_position, layout_position_rotation(EulerOrder::ZYX));
  bone_of.push_back(-1);
  // Iterative depth-first walk (no recursion on file-controlled depth).
  std::vector<std::pair<int, std::size_t>> stack{{-1, 0}};
  while (!stack.empty()) {
    auto& [bone, next] = stack.back();
    const auto& kids = children[bone + 1];
    if (next == kids.size()) {
      if (bone >= 0 && kids.empty()) {
        const AsfBone& B = asf.bones[bone];
        sb.add_end_site(joint_of[bone], B.direction * B.length);
      }
      stack.pop_back();
      continue;
    }
    const int child = kids[next++];
    const AsfBone& C = asf.bones[child];
    const int parent_joint = bone < 0 ? 0 : joint_of[bone];
    const Vec3 offset = bone < 0 ? Vec3{} : asf.bones[bone].direction * asf.bones[bone].length;
    bool rotates = false;
    for (AsfDof d : C.dofs) rotates = rotates || (d == AsfDof::RX || d == AsfDof::RY || d == AsfDof::RZ);
    joint_of[child] = sb.add_joint(C.name, parent_joint, offset, rotates ? layout_rotation(EulerOrder::ZYX) : ChannelLayout{});
    bone_of.push_back(child);
    stack.push_back({child, 0});
  }
  auto skel = sb.build();
  if (!skel) return skel.error();

  const int nf = amc ? amc->num_frames() : 0;
  const int nj = skel->num_joints();
  if (amc && amc->values_per_frame != [&] {
        int n = static_cast<int>(asf.root_order.size());
        for (const auto& b : asf.bones) n += static_cast<int>(b.dofs.size());
        return n;
      }())
    return Error{"the AMC motion was read against a different ASF skeleton"};
  Clip clip(nj, nf, frame_time);
  // Per-bone constant frames and value offsets.
  std::vector<Quat> axis(nb + 1), axis_inv(nb + 1);
  axis[0] = acclaim_axis(asf.root_axis, asf.root_orientation, asf.degrees);
  std::vector<int> first(nb);
  int nv = static_cast<int>(asf.root_order.size());
  for (std::size_t b = 0; b < nb; ++b) {
    axis[b + 1] = acclaim_axis(asf.bones[b].axis_order, asf.bones[b].axis, asf.degrees);
    first[b] = nv;
    nv += static_cast<int>(asf.bones[b].dofs.size());
  }
  for (std::size_t i = 0; i <= nb; ++i) axis_inv[i] = quat_conj(axis[i]);
  const bool deg = amc ? amc->degrees : true;
  auto rad = [deg](double a) { return deg ? deg_to_rad(a) : a; };

  for (int f = 0; f < nf; ++f) {
    const double* v = amc->values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(nv);
    for (int j = 0; j < nj; ++j) {
      const int b = bone_of[j];
      const std::vector<AsfDof>& dofs = b < 0 ? asf.root_order : asf.bones[b].dofs;
      const double* dv = v + (b < 0 ? 0 : first[b]);
      Quat m = quat_identity();
      Vec3 t{};
      bool translated = false;
      for (std::size_t k = 0; k < dofs.size(); ++k) {
        switch (dofs[k]) {
          case AsfDof::RX:
            m = quat_from_axis_index(0, rad(dv[k])) * m;
            break;
          case AsfDof::RY:
            m = quat_from_axis_index(1, rad(dv[k])) * m;
            break;
          case AsfDof::RZ:
            m = quat_from_axis_index(2, rad(dv[k])) * m;
            break;
          case AsfDof::TX:
            t.x = dv[k];
            translated = true;
            break;
          case AsfDof::TY:
            t.y = dv[k];
            translated = true;
            break;
          case AsfDof::TZ:
            t.z = dv[k];
            translated = true;
            break;
          case AsfDof::L:
            break;  // bone stretching: not representable in BVH; ignored
        }
      }
      const std::size_t ai = static_cast<std::size_t>(b + 1);
      clip.rotation(f, j) = quat_normalize(axis[ai] * m * axis_inv[ai]);
      if (b < 0) {
        clip.translation(f, j) = translated ? t : asf.root_position;
      } else {
        clip.translation(f, j) = skel->offset(j) + (translated ? quat_rotate(axis[ai], t) : Vec3{});
      }
    }
  }
  return Motion{std::move(skel).value(), std::move(clip)};
}

}  // namespace segue
