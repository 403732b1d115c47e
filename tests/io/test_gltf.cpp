// glTF export read back by tinygltf: nodes, hierarchy, skin, animation channels and keys.
#include "segue/io/gltf.h"

#include <tiny_gltf.h>

#include "segue/clip/fk.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

TEST(Gltf, SampleWalkReadsBackWithItsSkeletonAndAnimation) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs()[0], 30);
  const std::string path = test::temp_path("segue_walk.glb");
  ASSERT_TRUE(save_glb(s, c, path).ok());
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, path)) << err;
  ASSERT_EQ(m.nodes.size(), static_cast<std::size_t>(s.num_joints()) + 1);  // joints and the armature
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.skins[0].joints.size(), static_cast<std::size_t>(s.num_joints()));
  for (int j = 0; j < s.num_joints(); ++j) {
    EXPECT_EQ(m.nodes[j].name, s.name(j));
    if (s.parent(j) >= 0) {
      const auto& ch = m.nodes[s.parent(j)].children;
      EXPECT_NE(std::find(ch.begin(), ch.end(), j), ch.end());
    }
  }
  ASSERT_EQ(m.animations.size(), 1u);
  const auto& a = m.animations[0];
  int rotations = 0, translations = 0;
  for (const auto& ch : a.channels) {
    rotations += ch.target_path == "rotation";
    translations += ch.target_path == "translation";
    const auto& sm = a.samplers[ch.sampler];
    EXPECT_EQ(m.accessors[sm.input].count, static_cast<std::size_t>(c.num_frames()));
    EXPECT_EQ(m.accessors[sm.output].count, static_cast<std::size_t>(c.num_frames()));
  }
  EXPECT_EQ(rotations, s.num_joints());
  EXPECT_GE(translations, 1);
  const auto& times = m.accessors[a.samplers[0].input];
  EXPECT_NEAR(times.maxValues.at(0), c.duration(), 1e-5);
  // A key: the root translation of frame 10, in metres (the sample is in centimetres).
  for (const auto& ch : a.channels) {
    if (ch.target_node != 0 || ch.target_path != "translation") continue;
    const auto& acc = m.accessors[a.samplers[static_cast<std::size_t>(ch.sampler)].output];
    const auto& view = m.bufferViews[acc.bufferView];
    const float* v = reinterpret_cast<const float*>(m.buffers[0].data.data() + view.byteOffset + acc.byteOffset) + 3 * 10;
    EXPECT_NEAR(v[1], c.translation(10, 0).y * 0.01, 1e-5);
  }
  EXPECT_FALSE(save_glb(s, Clip(3, 2, 0.1), path).ok());  // a clip of another skeleton
}
