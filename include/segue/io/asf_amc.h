#pragma once
// Acclaim skeleton (ASF) and motion (AMC) files, as in the CMU motion-capture database. See
// docs/formats/asf_amc.md. The documents keep the files' own units and angle unit; motion.h's
// motion_from_asf_amc evaluates them.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "segue/base/error.h"
#include "segue/math/euler.h"
#include "segue/math/vec3.h"

namespace segue {

enum class AsfDof : std::uint8_t { TX, TY, TZ, RX, RY, RZ, L };
std::string_view asf_dof_name(AsfDof d);

struct AsfBone {
  int id = 0;
  std::string name;
  Vec3 direction;                           // unit vector in the global rest frame
  double length = 0;                        // file length units
  std::array<double, 3> axis{};             // the "axis" angles, one per letter of axis_order, in the file's angle unit
  EulerOrder axis_order = EulerOrder::XYZ;  // letters as written: the first is applied first
  std::vector<AsfDof> dofs;                 // in the order the AMC lists their values
  int parent = -1;                          // bone index, -1 = the root
};

struct AsfSkeleton {
  std::string name;
  double mass_unit = 1, length_unit = 1;
  bool degrees = true;             // ":units angle deg" (default) or "rad"
  std::vector<AsfDof> root_order;  // e.g. TX TY TZ RX RY RZ
  EulerOrder root_axis = EulerOrder::XYZ;
  Vec3 root_position;
  std::array<double, 3> root_orientation{};
  std::vector<AsfBone> bones;             // as listed in :bonedata
  int find(std::string_view name) const;  // bone index or -1
};

struct AmcMotion {
  bool degrees = true;             // :DEGREES / :RADIANS (default degrees)
  std::vector<int> frame_numbers;  // as written (CMU starts at 1)
  // Values per frame: the root's (root_order) then each bone's dofs in bone order; bones missing
  // from a frame keep 0.
  int values_per_frame = 0;
  std::vector<double> values;
  int num_frames() const { return static_cast<int>(frame_numbers.size()); }
};

Result<AsfSkeleton> parse_asf(std::string_view text, std::string_view file_name);
Result<AsfSkeleton> read_asf(const std::string& path);
Result<AmcMotion> parse_amc(std::string_view text, std::string_view file_name, const AsfSkeleton& skeleton);
Result<AmcMotion> read_amc(const std::string& path, const AsfSkeleton& skeleton);

}  // namespace segue
