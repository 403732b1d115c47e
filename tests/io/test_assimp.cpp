// FK world positions against Assimp's node transforms for every shared BVH (Assimp is a test
// dependency only). Assimp reads position channels as replacing OFFSET (on 6-channel joints), so
// segue is forced to the same reading here. Assimp keeps keys in float; the comparison
// evaluates its keys in double.
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <map>

#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "segue/io/scene.h"

#include <set>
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
        worst = std::max(worst, length(it->second - ours[j]));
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

// Geno.fbx's meshes as segue reads them have the vertex, triangle and bone counts Assimp itself
// reports for the same file with the same post-processing (segue keeps skinned meshes only).
TEST(Assimp, GenoMeshCountsAreAssimpsOwn) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::string f = root + "/../characters/geno/Geno.fbx";
  const aiScene* scene = aiImportFile(
      f.c_str(),
      aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_LimitBoneWeights | aiProcess_GenSmoothNormals | aiProcess_ValidateDataStructure);
  ASSERT_NE(scene, nullptr) << aiGetErrorString();
  std::size_t verts = 0, tris = 0;
  std::set<std::string> bones;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    if (m->mNumBones == 0) continue;
    verts += m->mNumVertices;
    for (unsigned k = 0; k < m->mNumFaces; ++k) tris += m->mFaces[k].mNumIndices == 3;
    for (unsigned b = 0; b < m->mNumBones; ++b) bones.insert(m->mBones[b]->mName.C_Str());
  }
  aiReleaseImport(scene);
  auto sc = read_scene(f);
  ASSERT_TRUE(sc.ok()) << sc.error().to_string();
  std::size_t our_verts = 0, our_tris = 0;
  std::set<int> used;
  for (const SkinnedMesh& m : sc->meshes) {
    our_verts += m.positions.size();
    our_tris += m.triangles.size();
    for (std::size_t v = 0; v < m.joints.size(); ++v)
      for (int k = 0; k < 4; ++k)
        if (m.joints[v][k] >= 0 && m.weights[v][k] > 0) used.insert(m.joints[v][k]);
  }
  std::printf("Geno.fbx: Assimp %zu vertices, %zu triangles, %zu bones; segue %zu, %zu, %zu joints weighted (%d in the skeleton)\n", verts, tris, bones.size(),
              our_verts, our_tris, used.size(), sc->skeleton.num_joints());
  EXPECT_EQ(our_verts, verts);
  EXPECT_EQ(our_tris, tris);
  EXPECT_LE(used.size(), bones.size());
  for (const std::string& b : bones) EXPECT_GE(sc->skeleton.find(b), 0) << "bone " << b << " is not a joint";
}
