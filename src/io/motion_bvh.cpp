#include <cmath>

#include "segue/base/parallel.h"

#include "segue/io/motion.h"

namespace segue {

std::string_view offset_mode_name(OffsetMode m) {
  switch (m) {
    case OffsetMode::Auto:
      return "auto";
    case OffsetMode::Replace:
      return "replace";
    case OffsetMode::Add:
      return "add";
  }
  return "auto";
}

std::optional<OffsetMode> offset_mode_from_name(std::string_view s) {
  if (s == "auto") return OffsetMode::Auto;
  if (s == "replace") return OffsetMode::Replace;
  if (s == "add") return OffsetMode::Add;
  return std::nullopt;
}

namespace {

// Evidence for add vs replace. For each joint axis with a position channel and a non-zero
// OFFSET o, compare the mean distance of the channel values v from o (small when they replace
// it) with their mean distance from 0 (small when they are displacements added to it). The
// difference is at most |o|, so score = sum(mean|v - o| - mean|v|) / sum|o| lies in [-1, 1]:
// -1 when the channels repeat OFFSET (Bandai Namco), +1 when they hover around zero (Character
// Creator rooted at CC_Base_Hip). Axes with o == 0 read the same either way and do not count;
// large travel on an axis with a tiny OFFSET adds almost nothing to either side.
OffsetMode decide_offset_mode(const BvhDocument& doc, std::string& reason) {
  double num = 0, den = 0;
  int axes = 0;
  for (const BvhJoint& j : doc.joints) {
    for (int c = 0; c < j.channels.count; ++c) {
      if (!is_position(j.channels[c])) continue;
      const double off = j.offset[channel_axis(j.channels[c])];
      if (off == 0.0 || doc.num_frames == 0) continue;
      double from_off = 0, from_zero = 0;
      for (int f = 0; f < doc.num_frames; ++f) {
        const double v = doc.frame(f)[j.first_channel + c];
        from_off += std::fabs(v - off);
        from_zero += std::fabs(v);
      }
      num += (from_off - from_zero) / doc.num_frames;
      den += std::fabs(off);
      ++axes;
    }
  }
  if (axes == 0 || den == 0) {
    reason = "no joint with position channels has a non-zero OFFSET on those axes: add and replace agree";
    return OffsetMode::Replace;
  }
  const double score = num / den;
  char buf[200];
  std::snprintf(buf, sizeof buf, "evidence %+.2f over %d position channel(s) with non-zero OFFSET (-1: values repeat OFFSET, +1: values are displacements)",
                score, axes);
  if (score > 0) {
    reason = std::string(buf) + ": added to OFFSET";
    return OffsetMode::Add;
  }
  reason = std::string(buf) + ": they replace OFFSET";
  return OffsetMode::Replace;
}

}  // namespace

Result<Motion> motion_from_bvh(const BvhDocument& doc, OffsetMode mode, BvhImportInfo* info) {
  std::string reason = "forced by the user";
  if (mode == OffsetMode::Auto) mode = decide_offset_mode(doc, reason);
  bool scale = false;
  SkeletonBuilder b;
  int channel = 0;
  for (const BvhJoint& j : doc.joints) {
    if (j.first_channel != channel) return Error{"joint '" + j.name + "': channel index does not follow the previous joint's"};
    channel += j.channels.count;
    b.add_joint(j.name, j.parent, j.offset, j.channels);
    scale = scale || j.channels.has_scale();
  }
  if (channel != doc.num_channels) return Error{"the joints' channels do not add up to the document's channel count"};
  if (doc.values.size() != static_cast<std::size_t>(doc.num_frames) * static_cast<std::size_t>(doc.num_channels))
    return Error{"the document's values do not match frames x channels"};
  for (const BvhEndSite& e : doc.end_sites) b.add_end_site(e.parent, e.offset, e.slot);
  auto skel = b.build();
  if (!skel) return skel.error();

  const int nj = static_cast<int>(doc.joints.size());
  Clip clip(nj, doc.num_frames, doc.frame_time);
  // Frames are independent: convert them in parallel blocks (sin/cos per channel dominate).
  parallel_for(0, doc.num_frames, 256, 0, [&](long long first, long long last) {
    for (int f = static_cast<int>(first); f < static_cast<int>(last); ++f) {
      const double* v = doc.frame(f);
      Quat* rot = clip.rotations(f).data();
      Vec3* pos = clip.translations(f).data();
      for (int ji = 0; ji < nj; ++ji) {
        const BvhJoint& j = doc.joints[ji];
        Vec3 t = j.offset;
        Quat q = quat_identity();
        const double* jv = v + j.first_channel;
        for (int c = 0; c < j.channels.count; ++c) {
          const Channel ch = j.channels[c];
          if (is_rotation(ch)) {
            q = q * quat_from_axis_index(channel_axis(ch), deg_to_rad(jv[c]));
          } else if (is_position(ch)) {
            const int a = channel_axis(ch);
            t[a] = mode == OffsetMode::Add ? j.offset[a] + jv[c] : jv[c];
          }
        }
        rot[ji] = q;
        pos[ji] = t;
      }
    }
  });
  if (info) {
    info->offset_mode = mode;
    info->reason = reason;
    info->ignored_scale = scale;
  }
  return Motion{std::move(skel).value(), std::move(clip)};
}

BvhDocument bvh_from_motion(const Skeleton& skeleton, const Clip& clip, const BvhExportOptions& options) {
  const int nj = skeleton.num_joints();
  const int nf = clip.num_frames();
  BvhDocument doc;
  doc.num_frames = nf;
  doc.frame_time = clip.frame_time();

  struct Plan {
    bool position = false;
    std::optional<EulerOrder> order;
  };
  std::vector<Plan> plan(static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) {
    const ChannelLayout& l = skeleton.layout(j);
    Plan& p = plan[j];
    bool moves = false, turns = false;
    for (int f = 1; f < nf && !moves; ++f) moves = !(clip.translation(f, j) == clip.translation(0, j));
    for (int f = 0; f < nf && !turns; ++f) turns = quat_angle_between(clip.rotation(f, j), quat_identity()) > 0.0;
    p.position = moves || (skeleton.parent(j) < 0 && l.has_position());
    if (l.has_rotation() || turns) {
      p.order = options.rotation_order ? options.rotation_order : l.euler_order();
      if (!p.order) p.order = EulerOrder::ZYX;
    }
    BvhJoint bj;
    bj.name = skeleton.name(j);
    bj.parent = skeleton.parent(j);
    bj.first_channel = doc.num_channels;
    if (p.position) {
      bj.offset = Vec3{};
      bj.channels = p.order ? layout_position_rotation(*p.order) : ChannelLayout{};
      if (!p.order) {
        bj.channels.push(Channel::Xposition);
        bj.channels.push(Channel::Yposition);
        bj.channels.push(Channel::Zposition);
      }
    } else {
      bj.offset = nf > 0 ? clip.translation(0, j) : skeleton.offset(j);
      if (p.order) bj.channels = layout_rotation(*p.order);
    }
    doc.num_channels += bj.channels.count;
    doc.joints.push_back(std::move(bj));
  }
  for (const EndSite& e : skeleton.end_sites()) doc.end_sites.push_back({e.parent, e.offset, e.slot});

  doc.values.resize(static_cast<std::size_t>(nf) * static_cast<std::size_t>(doc.num_channels));
  std::vector<std::array<double, 3>> prev(static_cast<std::size_t>(nj), {0, 0, 0});
  for (int f = 0; f < nf; ++f) {
    double* v = doc.values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(doc.num_channels);
    for (int j = 0; j < nj; ++j) {
      const Plan& p = plan[j];
      double* jv = v + doc.joints[j].first_channel;
      if (p.position) {
        const Vec3 t = clip.translation(f, j);
        *jv++ = t.x;
        *jv++ = t.y;
        *jv++ = t.z;
      }
      if (p.order) {
        auto& ref = prev[j];
        ref = euler_from_quat(*p.order, clip.rotation(f, j), ref);
        for (int k = 0; k < 3; ++k) jv[k] = rad_to_deg(ref[k]);
      }
    }
  }
  return doc;
}

}  // namespace segue
