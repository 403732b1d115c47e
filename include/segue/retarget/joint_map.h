#pragma once
// Mapping a source skeleton's joints onto a skeleton definition: names (normalized, synonyms),
// then structure (chains between mapped joints), checked against the hierarchy and, for sided
// joints, against the pose (a left/right swap is an error). Every mapped joint says how it was
// mapped and how sure the mapper is.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/clip/clip.h"
#include "segue/retarget/definition.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

enum class MapMethod : std::uint8_t { Unmapped, Override, Name, Synonym, Chain };
std::string_view map_method_name(MapMethod m);

struct JointMatch {
  int source = -1;  // source joint index, -1 when the source lacks this joint
  MapMethod method = MapMethod::Unmapped;
  double confidence = 0;  // 1 exact name or override; lower for synonyms further down the list and chains
};

struct JointMap {
  std::vector<JointMatch> joints;     // one per definition joint
  std::vector<int> target_of_source;  // source joint -> definition joint it is mapped to, or -1 (folded into an ancestor)
  std::vector<std::string> warnings;
  int num_mapped() const;
};

// Manual overrides: definition joint name -> source joint name, or nullopt to leave it unmapped.
using MapOverrides = std::map<std::string, std::optional<std::string>>;
// {"map": {"LeftUpArm": "mixamorig:LeftArm", "Spine1": null}}
Result<MapOverrides> load_map_overrides(const std::string& path);

// `pose` (optional): a clip of the source whose first frame is used for the left/right check;
// without it the rest pose is used. Fails when a required definition joint finds no source
// joint, when overrides name unknown joints, and on a left/right swap.
Result<JointMap> map_joints(const Skeleton& source, const Clip* pose, const SkeletonDefinition& def, const MapOverrides& overrides = {});

// The joints every user of a body needs: the feet (contacts, foot locking, markers) and the hips.
// The one feet finder: by the definition's names when the skeleton has them (a retargeted clip),
// else through map_joints onto it (names of any exporter: "l_ankle",
// "mixamorig:LeftFoot", Bandai's "Foot_L"). -1 where the skeleton has no such joint.
struct BodyJoints {
  int left_foot = -1, right_foot = -1, hips = -1;
  bool has_feet() const { return left_foot >= 0 && right_foot >= 0; }
};
BodyJoints find_body_joints(const Skeleton& skeleton, const Clip* pose, const SkeletonDefinition& definition);
// The same read off a map already made onto `definition`; mapped_joint: one joint by its
// definition name (-1 when the definition has no such joint or nothing maps to it).
BodyJoints body_joints(const JointMap& map, const SkeletonDefinition& definition);
int mapped_joint(const JointMap& map, const SkeletonDefinition& definition, std::string_view name);

}  // namespace segue
