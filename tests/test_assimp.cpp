// FK world positions against Assimp's node transforms for every shared BVH (Assimp is a test
// dependency only). Assimp reads position channels as replacing OFFSET (on 6-channel joints), so
// segue is forced to the same reading here. Assimp keeps keys in float; the comparison
// evaluates its keys in double.
#include <assimp/cimport.h>
#include <assimp/scene.h>

#include <map>

#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "test_util.h"

using namespace segue;

namespace {
struct Affine {
  Quat r;
  Vec3 t;
};
Affine compose(const Affine& a, const Affine& b) { return {a.r * b.r, a.t + quat_rotate(a.r, b.t)}; }

Affine from_matrix(const aiMatrix4x4& m) {
  Mat3 r{{{m.a1, m.a2, m.a3}, {m.b1, m.b2, m.b3}, {m.c1, m.c2, m.c3}}};
  return {quat_from_mat3(r), {m.a4, m.b4, m.c4}};
}
}  // namespace

TEST(Assimp, FkMatchesAssimpNodeTransformsOnEverySharedBvh) {
  const auto files = test::shared_files(".bvh");
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  double overall = 0;
  int compared_files = 0;
  for (const auto& f : files) {
    const aiScene* scene = aiImportFile(f.c_str(), 0);
    ASSERT_NE(scene, nullptr) << f << ": " << aiGetErrorString();
    ASSERT_GE(scene->mNumAnimations, 1u);
    const aiAnimation* anim = scene->mAnimations[0];
    std::map<std::string, const aiNodeAnim*> channels;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];

    LoadOptions opt;
    opt.offset_mode = OffsetMode::Replace;
    auto lm = load_motion(f, opt);
    ASSERT_TRUE(lm.ok()) << lm.error().to_string();
    const Skeleton& s = lm->motion.skeleton;
    const Clip& clip = lm->motion.clip;

    double worst = 0;
    const int step = std::max(1, clip.num_frames() / 40);
    for (int fr = 0; fr < clip.num_frames(); fr = (fr + step < clip.num_frames() || fr == clip.num_frames() - 1) ? fr + step : clip.num_frames() - 1) {
      std::map<std::string, Vec3> world;
      // Depth-first over Assimp's nodes, evaluating each animated node's keys at frame fr.
      std::vector<std::pair<const aiNode*, Affine>> stack{{scene->mRootNode, Affine{quat_identity(), {}}}};
      while (!stack.empty()) {
        auto [node, parent] = stack.back();
        stack.pop_back();
        Affine local = from_matrix(node->mTransformation);
        if (auto it = channels.find(node->mName.C_Str()); it != channels.end()) {
          const aiNodeAnim* na = it->second;
          const auto& pk = na->mPositionKeys[std::min<unsigned>(static_cast<unsigned>(fr), na->mNumPositionKeys - 1)].mValue;
          const auto& rk = na->mRotationKeys[std::min<unsigned>(static_cast<unsigned>(fr), na->mNumRotationKeys - 1)].mValue;
          local = {quat_normalize({rk.w, rk.x, rk.y, rk.z}), {pk.x, pk.y, pk.z}};
        }
        const Affine w = compose(parent, local);
        world[node->mName.C_Str()] = w.t;
        for (unsigned c = 0; c < node->mNumChildren; ++c) stack.push_back({node->mChildren[c], w});
      }
      const auto ours = fk_positions(s, clip, fr);
      for (int j = 0; j < s.num_joints(); ++j) {
        auto it = world.find(s.name(j));
        ASSERT_NE(it, world.end()) << f << ": Assimp has no node '" << s.name(j) << "'";
        worst = std::max(worst, length(it->second - ours[static_cast<std::size_t>(j)]));
      }
      if (fr == clip.num_frames() - 1) break;
    }
    aiReleaseImport(scene);
    EXPECT_LT(worst, 1e-4) << f;
    overall = std::max(overall, worst);
    ++compared_files;
  }
  std::printf("assimp: %d files, largest FK position difference %.3g length units\n", compared_files, overall);
}
