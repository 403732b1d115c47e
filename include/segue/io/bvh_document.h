#pragma once
// The BVH import form: exactly what a file says, in its own units and degrees, with each joint's
// channel layout as declared. io/motion.h turns it into the runtime Skeleton + Clip.
#include <string>
#include <vector>

#include "segue/base/big_buffer.h"
#include "segue/math/vec3.h"
#include "segue/skeleton/channels.h"

namespace segue {

struct BvhJoint {
  std::string name;
  int parent = -1;         // index into BvhDocument::joints, -1 for a ROOT
  Vec3 offset;             // OFFSET as written
  ChannelLayout channels;  // CHANNELS as written
  int first_channel = 0;   // index of this joint's first value within a frame
};

struct BvhEndSite {
  int parent = -1;
  Vec3 offset;
  int slot = 0;  // joints declared before it (so a writer puts it back in the same place)
};

struct BvhDocument {
  std::vector<BvhJoint> joints;  // declaration (pre-)order: parents before children
  std::vector<BvhEndSite> end_sites;
  int num_channels = 0;  // values per frame
  int num_frames = 0;
  double frame_time = 0;     // seconds
  BigVector<double> values;  // num_frames x num_channels, frame-major, as in the file

  const double* frame(int f) const { return values.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(num_channels); }
};

}  // namespace segue
