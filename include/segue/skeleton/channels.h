#pragma once
// The channel layout of one joint as a BVH file declares it, kept so a writer can reproduce it.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "segue/math/euler.h"

namespace segue {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation, Xscale, Yscale, Zscale };

std::string_view channel_name(Channel c);                         // "Xposition"
std::optional<Channel> channel_from_name(std::string_view name);  // case-insensitive
constexpr bool is_position(Channel c) { return c <= Channel::Zposition; }
constexpr bool is_rotation(Channel c) { return c >= Channel::Xrotation && c <= Channel::Zrotation; }
constexpr bool is_scale(Channel c) { return c >= Channel::Xscale; }
// Axis index 0..2 of any channel.
constexpr int channel_axis(Channel c) { return static_cast<int>(c) % 3; }

// Up to kMaxChannels channels in file order.
struct ChannelLayout {
  static constexpr int kMaxChannels = 9;
  std::array<Channel, kMaxChannels> channels{};
  std::uint8_t count = 0;

  Channel operator[](int i) const { return channels[i]; }
  void push(Channel c) { channels[count++] = c; }
  bool has_position() const;
  bool has_rotation() const;
  bool has_scale() const;
  int num_rotations() const;
  // The Euler order when the rotation channels are exactly three distinct axes.
  std::optional<EulerOrder> euler_order() const;
  friend bool operator==(const ChannelLayout& a, const ChannelLayout& b) {
    if (a.count != b.count) return false;
    for (int i = 0; i < a.count; ++i)
      if (a[i] != b[i]) return false;
    return true;
  }
};

// Xposition Yposition Zposition + the rotation channels of `order` (6 channels); rotations only (3).
ChannelLayout layout_position_rotation(EulerOrder order);
ChannelLayout layout_rotation(EulerOrder order);

}  // namespace segue
