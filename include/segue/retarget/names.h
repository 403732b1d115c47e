#pragma once
// Joint-name normalization for mapping skeletons from different exporters onto one definition.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace segue {

enum class Side : std::uint8_t { Center, Left, Right };
std::string_view side_name(Side s);

struct NormalizedName {
  Side side = Side::Center;
  std::string base;  // lowercase letters and digits, side marker and exporter prefixes removed
  std::string full;  // lowercase letters and digits of the whole name (namespace removed)
};

// "mixamorig7:LeftUpLeg" -> {Left, "upleg"}; "CC_Base_L_Thigh" -> {Left, "thigh"};
// "Shoulder_L" -> {Left, "shoulder"}; "lfemur" -> {Left, "femur"}; "rShldr" -> {Right, "shldr"};
// "LHipJoint" -> {Left, "hipjoint"}; "Spine1" -> {Center, "spine1"}.
// Removes a namespace (text up to the last ':'), the prefixes CC_Base_, RL_, ORG_, DEF_, MCH_, BN_,
// Bip01 and mixamorig, then a side marker as a word (Left/Right/L/R, any case, any position,
// separated by '_', '.', '-', ' ' or a case change). A single lowercase word starting with l or r
// counts as sided when `known_base` accepts the rest (CMU's lfemur, DAZ's lShldr).
NormalizedName normalize_joint_name(std::string_view name, const std::function<bool(std::string_view)>& known_base = {});

}  // namespace segue
