#pragma once
// Motion-matching features of database frames (match/schema.h says what each channel holds), and
// their normalization. Raw features are what the database stores (they do not depend on the other
// clips); normalization is computed over every row when a search is built, so adding clips changes
// only the spreads, not the stored values.
//
// Cost: one forward-kinematics pass per frame, O(frames x joints).
#include <cstdint>
#include <span>
#include <vector>

#include "segue/clip/clip.h"
#include "segue/match/schema.h"
#include "segue/skeleton/skeleton.h"

namespace segue {

// Features of every frame of one clip, frames x schema.values() floats, row-major, appended to `out`.
// `joints`: schema_joints(schema, skeleton).
void clip_match_features(const Skeleton& skeleton, const Clip& clip, const MatchSchema& schema, std::span<const int> joints, std::vector<float>& out);

// Per value: normalized = (raw - offset) * scale, scale = weight / spread of its channel (0 for a
// channel of weight 0 or without spread).
struct FeatureNormalization {
  std::vector<float> offset, scale;
  static FeatureNormalization of(const MatchSchema& schema, std::span<const float> raw, int rows);
  void apply(std::span<const float> raw, std::span<float> normalized) const;
};

// The root's ground (heading and horizontal position) of a frame: the character frame of features.
struct CharacterFrame {
  double yaw = 0, x = 0, z = 0;
  static CharacterFrame of(const Clip& clip, int frame);
  // World (x, z) into this frame, and a world heading into this frame's.
  void to_local(double wx, double wz, double& lx, double& lz) const;
};

}  // namespace segue
