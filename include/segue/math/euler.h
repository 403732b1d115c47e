#pragma once
// Euler angles <-> quaternions for the six Tait-Bryan axis orders.
//
// Convention (the one BVH uses, see docs/conventions.md): an order lists axes as the file lists its
// rotation channels, and angles compose *intrinsically in that order*: for order ZXY with angles
// (a, b, c), q = Rz(a) * Rx(b) * Ry(c) acting on column vectors. Angles here are radians; degrees
// cross only the io boundary.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "segue/math/quat.h"

namespace segue {

enum class EulerOrder : std::uint8_t { XYZ, XZY, YXZ, YZX, ZXY, ZYX };
inline constexpr std::array<EulerOrder, 6> kAllEulerOrders{EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                                                           EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

// Axis indices (0 = x, 1 = y, 2 = z) in listed order.
std::array<int, 3> euler_axes(EulerOrder order);
std::string_view euler_order_name(EulerOrder order);                     // "XYZ" ...
std::optional<EulerOrder> euler_order_from_name(std::string_view name);  // case-insensitive "zxy"
std::optional<EulerOrder> euler_order_from_axes(int a0, int a1, int a2);

// q = R_{axes[0]}(e[0]) * R_{axes[1]}(e[1]) * R_{axes[2]}(e[2]).
Quat quat_from_euler(EulerOrder order, const std::array<double, 3>& e);

// Euler angles of q whose values are nearest (per component, after choosing between the two
// solution families and adding multiples of 2 pi) to `reference`. Pass the previous frame's angles
// for continuity, so that written curves never flip by +-180 degrees. In gimbal lock (middle angle
// within ~1e-7 rad of +-90 degrees) the first angle is taken from the reference and the third
// absorbs the rest, so the rotation is still reproduced exactly.
std::array<double, 3> euler_from_quat(EulerOrder order, const Quat& q, const std::array<double, 3>& reference = {0, 0, 0});

// Wrap every component of `e` by multiples of 2 pi to be nearest `reference` (no family switch).
std::array<double, 3> euler_wrap_near(const std::array<double, 3>& e, const std::array<double, 3>& reference);

}  // namespace segue
