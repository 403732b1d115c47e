#pragma once
// Skeleton definitions as data (data/skeletons/*.json, documented in docs/skeleton_definitions.md):
// joints with parents, rest offsets (the rest pose, e.g. a T-pose), side, weight, synonyms, and
// structural hints for mapping. The canonical humanoid and a crab ship with segue; users supply
// their own files.
#include <string>
#include <vector>

#include "segue/base/error.h"
#include "segue/retarget/names.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

struct JointDefinition {
  std::string name;
  int parent = -1;  // index into SkeletonDefinition::joints
  Vec3 offset;      // rest offset in the parent's frame
  Side side = Side::Center;
  double weight = 1;                  // importance in frame distances (0 for fingers and the like)
  bool required = false;              // a source that lacks it cannot be mapped onto this definition
  std::vector<std::string> synonyms;  // normalized bases (see names.h), best first
  int aim = -1;                       // child whose direction this joint's bone is; -1: first child
};

// Joints between two mapped joints that are assigned by their position along the source chain
// (first to first, last to last), not by name: spines are named too differently for names.
// When `to` is unmapped (a rig without a neck) the chain runs to the first mapped child of `to`.
// `required`: a source must have at least one joint for the chain (a humanoid needs one spine joint).
struct ChainDefinition {
  int from = -1, to = -1;
  std::vector<int> joints;
  bool required = false;
};

struct SkeletonDefinition {
  std::string name, kind, description, length_unit;
  std::vector<JointDefinition> joints;  // parents first
  std::vector<std::pair<int, Vec3>> end_sites;
  std::vector<ChainDefinition> chains;
  std::vector<int> leg;          // joints whose bone lengths sum to the leg length (root scaling)
  std::vector<int> root_anchor;  // joints whose mean position is scaled (e.g. the hip joints); empty: the root
  std::vector<int> contacts;     // joints that touch the ground (feet): their heights are kept
  // Segments (from, to) whose summed directions give the body's up and forward, for the
  // left/right check: "orientation": {"up": [["Hips", "Head"]], "forward": [["LeftFoot", "LeftToe"], ...]}.
  std::vector<std::pair<int, int>> up, forward;

  int find(std::string_view name) const;
  Skeleton skeleton() const;  // rest pose; root gets position + rotation channels
  bool is_humanoid() const { return kind == "humanoid"; }
};

Result<SkeletonDefinition> parse_definition(std::string_view json_text, std::string_view file_name);
Result<SkeletonDefinition> load_definition(const std::string& path);
// NAME (a file data/skeletons/NAME.json in the definitions folder) or a path to a .json file.
Result<SkeletonDefinition> find_definition(const std::string& name_or_path);
// The folder holding the shipped definitions: $SEGUE_DATA_DIR/skeletons, else the source tree's.
std::string definitions_dir();

}  // namespace segue
