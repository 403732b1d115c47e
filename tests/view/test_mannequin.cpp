// view/mannequin.h: a body that is right on every skeleton. The shape check runs on every shared
// motion file (and the built-in samples), in the pose the body was made in and on frames across
// the clip, and must fail on a body whose vertices follow bones far from them.
#include "segue/view/mannequin.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {

// The limits a good body keeps (fractions of its height): every vertex within 15% of a bone of
// each joint it is weighted to (a thick torso's surface lies ~10% from its spine), no triangle edge
// longer than 20%, and every bone of the body covered.
constexpr double kBoneDistance = 0.15, kEdge = 0.2, kCoverage = 0.95;

struct Worst {
  BodyShape shape;
  int frame = -1;  // -1: the bind pose
};

// The body on its bind pose and on `frames` frames spread over the clip; the worst of each figure.
Worst worst_shape(const Skeleton& s, const Clip& clip, const Body& body, int frames = 6) {
  Worst w;
  const auto take = [&](const BodyShape& b, int frame) {
    if (b.bone_distance > w.shape.bone_distance || b.edge > w.shape.edge || b.coverage < w.shape.coverage) w.frame = frame;
    w.shape.height = b.height;
    if (b.bone_distance > w.shape.bone_distance) w.shape.worst_joint = b.worst_joint;
    w.shape.bone_distance = std::max(w.shape.bone_distance, b.bone_distance);
    w.shape.edge = std::max(w.shape.edge, b.edge);
    w.shape.coverage = std::min(w.shape.coverage, b.coverage);
  };
  const std::vector<Quat> bind = body.bind_rotations.empty() ? std::vector<Quat>(s.num_joints(), quat_identity()) : body.bind_rotations;
  take(measure_body_shape(s, body, bind, body.bind_positions), -1);
  std::vector<Quat> wr(s.num_joints());
  std::vector<Vec3> wp(s.num_joints());
  for (int k = 0; k < frames && clip.num_frames() > 0; ++k) {
    const int f = clip.num_frames() == 1 ? 0 : k * (clip.num_frames() - 1) / std::max(1, frames - 1);
    fk_frame(s, clip.rotations(f), clip.translations(f), wr, wp);
    take(measure_body_shape(s, body, wr, wp), f);
  }
  return w;
}

bool good(const BodyShape& b) { return b.bone_distance <= kBoneDistance && b.edge <= kEdge && b.coverage >= kCoverage; }

}  // namespace

TEST(Mannequin, TheShapeCheckFailsOnABodyWeightedToFarBones) {
  struct {
    Skeleton skeleton;
    Clip clip;
  } m{sample_humanoid(), {}};
  m.clip = generate_locomotion(m.skeleton, builtin_sample_specs().front());
  Body body = mannequin_for_motion(m.skeleton, m.clip);
  ASSERT_TRUE(good(worst_shape(m.skeleton, m.clip, body).shape));
  // Every vertex of one part sent to the joint farthest from it: a spike on every frame that moves.
  SkinnedMesh& mesh = body.meshes.front();
  const int far = m.skeleton.num_joints() - 1;
  for (std::size_t v = 0; v < mesh.positions.size() / 4; ++v) mesh.joints[v] = {far, -1, -1, -1}, mesh.weights[v] = {1, 0, 0, 0};
  EXPECT_FALSE(good(worst_shape(m.skeleton, m.clip, body).shape));
  // A body whose later parts collapsed onto the root leaves their bones bare.
  Body bare = mannequin_for_motion(m.skeleton, m.clip);
  SkinnedMesh& b = bare.meshes.front();
  for (std::size_t v = b.positions.size() / 3; v < b.positions.size(); ++v) b.positions[v] = bare.bind_positions[0];
  EXPECT_LT(worst_shape(m.skeleton, m.clip, bare).shape.coverage, kCoverage);
}

TEST(Mannequin, EverySharedSkeletonGetsABodyOfTheRightShape) {
  std::vector<std::string> files = test::shared_files(".bvh");
  for (const std::string& f : test::shared_files(".amc")) files.push_back(f);
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  int humanoids = 0;
  for (const std::string& f : files) {
    auto lm = load_motion(f);
    ASSERT_TRUE(lm.ok()) << f;
    const Skeleton& s = lm->motion.skeleton;
    const Clip& clip = lm->motion.clip;
    MannequinInfo info;
    const Body body = mannequin_for_motion(s, clip, &info);
    const Worst w = worst_shape(s, clip, body);
    humanoids += info.humanoid;
    std::printf("%-52s %3d joints %s %3d parts %3d folded: bone distance %.3f (%s), edge %.3f, coverage %.2f (frame %d)\n",
                f.substr(f.find("mocap/") + 6).c_str(), s.num_joints(), info.humanoid ? "humanoid" : "generic ", info.parts, info.folded, w.shape.bone_distance,
                w.shape.worst_joint >= 0 ? s.name(w.shape.worst_joint).c_str() : "-", w.shape.edge, w.shape.coverage, w.frame);
    EXPECT_TRUE(good(w.shape)) << f << ": bone distance " << w.shape.bone_distance << ", edge " << w.shape.edge << ", coverage " << w.shape.coverage
                               << " at frame " << w.frame;
    // Only the crab is not a humanoid among the shared files.
    EXPECT_EQ(info.humanoid, f.find("truebones") == std::string::npos) << f;
  }
  EXPECT_GT(humanoids, 100);
}
