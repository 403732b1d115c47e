#include "segue/skeleton/channels.h"
#include "segue/base/text.h"

namespace segue {

namespace {
constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation", "Xscale", "Yscale", "Zscale"};
}  // namespace

std::string_view channel_name(Channel c) { return kNames[static_cast<int>(c)]; }

std::optional<Channel> channel_from_name(std::string_view name) {
  for (int i = 0; i < 9; ++i)
    if (iequals(name, kNames[i])) return static_cast<Channel>(i);
  return std::nullopt;
}

bool ChannelLayout::has_position() const {
  for (int i = 0; i < count; ++i)
    if (is_position((*this)[i])) return true;
  return false;
}
bool ChannelLayout::has_rotation() const { return num_rotations() > 0; }
bool ChannelLayout::has_scale() const {
  for (int i = 0; i < count; ++i)
    if (is_scale((*this)[i])) return true;
  return false;
}
int ChannelLayout::num_rotations() const {
  int n = 0;
  for (int i = 0; i < count; ++i) n += is_rotation((*this)[i]) ? 1 : 0;
  return n;
}
std::optional<EulerOrder> ChannelLayout::euler_order() const {
  int axes[3], n = 0;
  for (int i = 0; i < count; ++i) {
    if (!is_rotation((*this)[i])) continue;
    if (n == 3) return std::nullopt;
    axes[n++] = channel_axis((*this)[i]);
  }
  if (n != 3) return std::nullopt;
  return euler_order_from_axes(axes[0], axes[1], axes[2]);
}

ChannelLayout layout_rotation(EulerOrder order) {
  ChannelLayout l;
  for (int a : euler_axes(order)) l.push(static_cast<Channel>(3 + a));
  return l;
}
ChannelLayout layout_position_rotation(EulerOrder order) {
  ChannelLayout l;
  l.push(Channel::Xposition);
  l.push(Channel::Yposition);
  l.push(Channel::Zposition);
  for (int a : euler_axes(order)) l.push(static_cast<Channel>(3 + a));
  return l;
}

}  // namespace segue
