// glTF export read back by tinygltf: nodes, hierarchy, skin, animation channels and keys.
#include "segue/io/gltf.h"

#include <tiny_gltf.h>

#include "segue/clip/fk.h"
#include "segue/io/scene.h"

#include <algorithm>
#include <cstdlib>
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

// A crafted animation cannot make the clip any size it says (issue 31): a channel keyed at 0 and
// 66,666 s beside the 30 fps ones became a 5.2 GB BVH using 10 GB even under SEGUE_MEMORY_LIMIT=1;
// it is refused by the memory budget, and key rates outside 1 to 10,000 a second are refused.
TEST(Gltf, CraftedKeySpansAndRatesAreRefusedBeforeMemoryIsSpent) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs()[0], 30);
  const std::string path = test::temp_path("segue_span.glb");
  ASSERT_TRUE(save_glb(s, c, path).ok());
  const auto craft = [&](const std::vector<float>& times, const std::string& out) {
    tinygltf::Model m;
    tinygltf::TinyGLTF io;
    std::string err, warn;
    ASSERT_TRUE(io.LoadBinaryFromFile(&m, &err, &warn, path)) << err;
    auto& buf = m.buffers[0].data;
    const auto add = [&](const std::vector<float>& v, int type) {
      while (buf.size() % 4) buf.push_back(0);
      tinygltf::BufferView bv;
      bv.buffer = 0;
      bv.byteOffset = buf.size();
      bv.byteLength = v.size() * 4;
      buf.insert(buf.end(), reinterpret_cast<const unsigned char*>(v.data()), reinterpret_cast<const unsigned char*>(v.data() + v.size()));
      m.bufferViews.push_back(bv);
      tinygltf::Accessor a;
      a.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
      a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
      a.type = type;
      a.count = type == TINYGLTF_TYPE_SCALAR ? v.size() : v.size() / 4;
      if (type == TINYGLTF_TYPE_SCALAR) {
        a.minValues = {*std::min_element(v.begin(), v.end())};
        a.maxValues = {*std::max_element(v.begin(), v.end())};
      }
      m.accessors.push_back(a);
      return static_cast<int>(m.accessors.size()) - 1;
    };
    std::vector<float> q;
    for (std::size_t k = 0; k < times.size(); ++k) q.insert(q.end(), {0, 0, 0, 1});
    tinygltf::AnimationSampler sm;
    sm.input = add(times, TINYGLTF_TYPE_SCALAR);
    sm.output = add(q, TINYGLTF_TYPE_VEC4);
    auto& anim = m.animations[0];
    anim.samplers.push_back(sm);
    // Replace the rotation channel of one joint (a glTF target takes one channel per path).
    for (auto& ch : anim.channels)
      if (ch.target_node == 3 && ch.target_path == "rotation") ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
    ASSERT_TRUE(io.WriteGltfSceneToFile(&m, out, false, true, false, true));
  };
  const std::string far = test::temp_path("segue_far_key.glb"), fast = test::temp_path("segue_fast_keys.glb");
  craft({0.0f, 66666.0f}, far);
  ::setenv("SEGUE_MEMORY_LIMIT", "1", 1);
  auto r = read_scene(far);
  ::unsetenv("SEGUE_MEMORY_LIMIT");
  ASSERT_FALSE(r.ok()) << r->clip.num_frames() << " frames read";
  EXPECT_NE(r.error().message.find("66666"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("would need"), std::string::npos) << r.error().message;
  std::vector<float> dense;
  for (int k = 0; k < 2000; ++k) dense.push_back(static_cast<float>(k) * 1e-6f);  // a million keys a second, the densest channel
  craft(dense, fast);
  auto f = read_scene(fast);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("times a second"), std::string::npos) << f.error().message;
}
