// FBX and glTF characters and animations through Assimp (issue 12): files written by Blender's
// exporters from shared BVH give the BVH's joint world positions on every frame; the Geno
// character's skeleton matches its BVH; malformed files are refused with the file named.
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "segue/base/file.h"
#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "segue/io/scene.h"
#include "segue/database/database.h"
#include "segue/io/gltf.h"
#include "segue/sample/locomotion.h"
#include "segue/view/mannequin.h"
#include "test_util.h"

using namespace segue;

namespace {
double height_of(const Skeleton& s, const Clip& c) {
  const Bounds b = motion_bounds(s, c);
  return b.max.y - b.min.y;
}
}  // namespace

// Blender 3.4 wrote each pair from a shared BVH (../shared/data/exports/SOURCES.md). glTF is in
// Blender units (the BVH's numbers); Blender's FBX writes centimetres with the armature scaled
// 100, which segue applies. Both are Y up like the BVH.
TEST(Scene, BlenderExportsGiveTheBvhTheyWereMadeFrom) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::string ex = root + "/../exports/blender-3.4/";
  struct Case {
    const char* file;
    const char* bvh;
    double scale;
  };
  const Case cases[] = {{"bandai_walk_001.fbx", "bandai-namco/dataset-2_walk_normal_001.bvh", 100},
                        {"bandai_walk_001.glb", "bandai-namco/dataset-2_walk_normal_001.bvh", 1},
                        {"cmu_01_01.fbx", "cmu-fairmotion/01_01.bvh", 100},
                        {"cmu_01_01.glb", "cmu-fairmotion/01_01.bvh", 1},
                        {"mixamo_Joe_Salsa-Dancing-6.fbx", "mixamo-ganimator/Joe_Salsa-Dancing-6.bvh", 100},
                        {"mixamo_Joe_Salsa-Dancing-6.glb", "mixamo-ganimator/Joe_Salsa-Dancing-6.bvh", 1}};
  for (const Case& c : cases) {
    auto a = load_motion(ex + c.file);
    ASSERT_TRUE(a.ok()) << c.file << ": " << a.error().to_string();
    auto b = load_motion(root + "/" + c.bvh);
    ASSERT_TRUE(b.ok());
    const Skeleton &sa = a->motion.skeleton, &sb = b->motion.skeleton;
    const Clip &ca = a->motion.clip, &cb = b->motion.clip;
    EXPECT_NEAR(ca.frame_time(), cb.frame_time(), 1e-6) << c.file;
    EXPECT_LE(std::abs(ca.num_frames() - cb.num_frames()), 1) << c.file;
    const double h = height_of(sb, cb) * c.scale;
    std::vector<std::pair<int, int>> same;
    for (int j = 0; j < sa.num_joints(); ++j)
      if (const int k = sb.find(sa.name(j)); k >= 0) same.emplace_back(j, k);
    EXPECT_GE(same.size(), static_cast<std::size_t>(sb.num_joints() - 2)) << c.file;
    double worst = 0;
    const int nf = std::min(ca.num_frames(), cb.num_frames());
    for (int f = 0; f < nf; ++f) {
      const auto pa = fk_positions(sa, ca, f), pb = fk_positions(sb, cb, f);
      for (auto [j, k] : same) worst = std::max(worst, length(pa[j] - pb[k] * c.scale) / h);
    }
    std::printf("%-34s %2d joints x %4d frames: largest joint position difference %.2g of the body height\n", c.file, static_cast<int>(same.size()), nf, worst);
    // glTF: to 3e-6 of the height. FBX: Blender's exporter drops keys that change less than 0.1%
    // of their magnitude, so the files differ from their BVH by up to 1.1% of the height (salsa),
    // 0.36% (walk); Blender's own reading of them differs as much, and segue reads them as Blender
    // does within 4e-6 (tests/fbx_blender_check.sh). A wrong axis, unit or frame is >10%.
    const bool fbx = std::string(c.file).find(".fbx") != std::string::npos;
    EXPECT_LT(worst, fbx ? 0.015 : 1e-4) << c.file;
  }
}

// Geno.fbx (a skinned character, no animation) has the skeleton of Geno_bind.bvh in its bind pose,
// and its meshes carry skin weights onto that skeleton.
TEST(Scene, GenoCharacterHasTheSkeletonOfItsBvhAndSkinnedMeshes) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::string dir = root + "/../characters/geno/";
  auto sc = read_scene(dir + "Geno.fbx");
  ASSERT_TRUE(sc.ok()) << sc.error().to_string();
  auto bvh = load_motion(dir + "Geno_bind.bvh");
  ASSERT_TRUE(bvh.ok());
  const Skeleton& sb = bvh->motion.skeleton;
  const std::vector<Vec3> pb = fk_positions(sb, bvh->motion.clip, 0);  // the file's frame is the bind pose
  const Bounds bb = motion_bounds(sb, bvh->motion.clip);
  const double h = bb.max.y - bb.min.y;
  int same = 0;
  double worst = 0;
  for (int j = 0; j < sc->skeleton.num_joints(); ++j)
    if (const int k = sb.find(sc->skeleton.name(j)); k >= 0) {
      worst = std::max(worst, length(sc->bind_positions[j] - pb[k]) / h);
      ++same;
    }
  std::printf("Geno.fbx: %d joints (%d in Geno_bind.bvh), largest bind position difference %.2g of the height; %zu meshes\n", sc->skeleton.num_joints(), same,
              worst, sc->meshes.size());
  EXPECT_GE(same, 50);
  EXPECT_LT(worst, 1e-3);
  ASSERT_FALSE(sc->meshes.empty());
  std::size_t verts = 0, tris = 0;
  for (const SkinnedMesh& m : sc->meshes) {
    verts += m.positions.size();
    tris += m.triangles.size();
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      const auto& w = m.weights[v];
      const float sum = w[0] + w[1] + w[2] + w[3];
      ASSERT_NEAR(sum, 1.0f, 1e-4f) << m.name << " vertex " << v;
      for (int k = 0; k < 4; ++k) ASSERT_LT(m.joints[v][k], sc->skeleton.num_joints());
    }
  }
  std::printf("Geno.fbx meshes: %zu vertices, %zu triangles\n", verts, tris);
  EXPECT_GT(verts, 10000u);
}

// Truncated and garbled FBX and glTF files are refused with the file named, never a crash; a file
// without a skeleton says what it holds.
TEST(Scene, MalformedFilesAreRefusedClearly) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::string ex = root + "/../exports/blender-3.4/";
  for (const char* name : {"bandai_walk_001.fbx", "bandai_walk_001.glb"}) {
    std::ifstream in(ex + name, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    const std::string bytes = all.str();
    ASSERT_GT(bytes.size(), 1000u);
    const std::string ext = std::filesystem::path(name).extension().string();
    for (const double keep : {0.0, 0.01, 0.3, 0.7}) {
      const std::string p = test::temp_path(std::string("cut_") + std::to_string(static_cast<int>(keep * 100)) + ext);
      std::ofstream(p, std::ios::binary) << bytes.substr(0, static_cast<std::size_t>(bytes.size() * keep));
      auto r = load_motion(p);
      if (r.ok()) {
        // Assimp may recover a prefix of a glTF; then the motion must still be whole.
        EXPECT_GT(r->motion.skeleton.num_joints(), 0) << p;
        continue;
      }
      EXPECT_EQ(r.error().file, p) << r.error().to_string();
      EXPECT_FALSE(r.error().message.empty());
    }
  }
  // A glTF with a mesh and no skin: no skeleton, named as such.
  const std::string p = test::temp_path("triangle.gltf");
  std::ofstream(p) << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
"bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})";
  auto r = load_motion(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no skeleton"), std::string::npos) << r.error().to_string();
}

// A folder of glTF animations builds a motion database like the BVH it was written from (glTF
// keeps floats, so transitions may differ in the last digits, not in number of clips and frames).
TEST(Scene, AFolderOfGltfBuildsADatabase) {
  const std::string bvh = test::write_sample_clips("scene_bvh");
  const std::string glb = test::temp_path("scene_glb");
  std::filesystem::create_directories(glb);
  const Skeleton s = sample_humanoid();
  for (const auto& spec : builtin_sample_specs()) {
    const Clip c = generate_locomotion(s, spec, 30);
    const Body body = make_mannequin_body(s, {});
    GltfExportOptions o;
    o.body = &body;
    ASSERT_TRUE(save_glb(s, c, glb + "/" + spec.name + ".glb", o).ok());
  }
  auto a = build_database(test::temp_path("from_bvh.sqlite"), {bvh});
  auto b = build_database(test::temp_path("from_glb.sqlite"), {glb});
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  EXPECT_EQ(b->clips, a->clips);
  EXPECT_EQ(b->frames, a->frames);
  EXPECT_NEAR(static_cast<double>(b->transitions), static_cast<double>(a->transitions), 0.1 * static_cast<double>(a->transitions) + 2);
}

// Assimp 5.2's glTF importer dereferences null on a skin without inverseBindMatrices (valid glTF:
// identity matrices). Read alone, in a database build on two threads, or among other files, such
// a file is an error naming it and the process goes on: the reads run in isolated processes.
TEST(Scene, AFileThatCrashesAssimpIsAnErrorAboutIt) {
  if (const char* e = std::getenv("SEGUE_ASSIMP_IN_PROCESS"); e && std::string(e) == "1") GTEST_SKIP() << "isolation switched off";
  const Skeleton s = sample_humanoid();
  const auto specs = builtin_sample_specs();
  const std::string dir = test::temp_path("crashes_assimp");
  std::filesystem::create_directories(dir);
  const Body body = make_mannequin_body(s, {});
  GltfExportOptions o;
  o.body = &body;
  const std::string good = dir + "/good.glb", bad = dir + "/bad.glb";
  ASSERT_TRUE(save_glb(s, generate_locomotion(s, specs[0], 30), good, o).ok());
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    bytes = all.str();
  }
  const auto at = bytes.find("\"inverseBindMatrices\"");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 21, "\"inverseBinXMatrices\"");  // same length: the GLB chunk sizes stay right
  std::ofstream(bad, std::ios::binary) << bytes;

  auto one = read_scene(bad);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().file, bad);
  EXPECT_NE(one.error().message.find("crashed the reader"), std::string::npos) << one.error().to_string();

  auto many = load_motions({good, bad, good}, {}, 2);
  ASSERT_EQ(many.size(), 3u);
  EXPECT_TRUE(many[0].ok());
  EXPECT_FALSE(many[1].ok());
  EXPECT_TRUE(many[2].ok());
  if (many[0].ok() && many[2].ok()) {
    EXPECT_EQ(many[0]->motion.clip.num_frames(), many[2]->motion.clip.num_frames());
  }

  DatabaseOptions d;
  d.transitions.threads = 2;
  auto db = build_database(test::temp_path("crashes_assimp.sqlite"), {dir}, d);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.error().file, bad) << db.error().to_string();

  // With another thread running (a Jupyter kernel, the viewer) the reader program isolates the
  // read: an error, not a crash of this process (it died with SIGSEGV), and good files still read,
  // from a path and from memory.
  std::atomic<bool> stop{false};
  std::thread other([&] {
    while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  auto threaded = read_scene(bad);
  const std::vector<std::uint8_t> mem(bytes.begin(), bytes.end());
  auto threaded_memory = read_scene_memory(mem, "glb", "bad bytes");
  auto threaded_good = read_scene(good);
  stop = true;
  other.join();
  ASSERT_FALSE(threaded.ok());
  EXPECT_NE(threaded.error().message.find("crashed the reader"), std::string::npos) << threaded.error().to_string();
  ASSERT_FALSE(threaded_memory.ok());
  EXPECT_NE(threaded_memory.error().message.find("crashed the reader"), std::string::npos) << threaded_memory.error().to_string();
  ASSERT_TRUE(threaded_good.ok()) << threaded_good.error().to_string();
  EXPECT_EQ(threaded_good->clip.num_frames(), many[0].ok() ? many[0]->motion.clip.num_frames() : -1);
  EXPECT_FALSE(threaded_good->meshes.empty());
}

// Blockman (written by Blender: two meshes, two materials, a checker texture embedded in the .glb
// and beside the .fbx, UVs) keeps its looks through either file, and through the isolated reader.
TEST(Scene, BlockmanKeepsItsMaterialsTextureAndUvs) {
  const std::string dir = test::shared_data() + "/../characters/blockman";
  if (test::shared_data().empty() || !std::filesystem::exists(dir)) GTEST_SKIP() << "no shared blockman";
  auto checker = read_text_file(dir + "/checker.png", 1 << 20);
  ASSERT_TRUE(checker.ok());
  for (const char* name : {"blockman.glb", "blockman.fbx"}) {
    SCOPED_TRACE(name);
    for (const bool isolated : {false, true}) {
      auto r = isolated ? std::move(read_scenes({dir + "/" + name}, 1)[0]) : read_scene(dir + "/" + name);
      ASSERT_TRUE(r.ok()) << r.error().to_string();
      ASSERT_EQ(r->meshes.size(), 2u);
      const SkinnedMesh* body = nullptr;
      const SkinnedMesh* head = nullptr;
      for (const auto& m : r->meshes) (m.material.texture ? body : head) = &m;
      ASSERT_TRUE(body && head) << "one mesh textured, one plain";
      EXPECT_EQ(body->material.name, "skin_checker");
      EXPECT_EQ(head->material.name, "head_blue");
      EXPECT_TRUE(body->material.authored);
      EXPECT_NEAR(head->material.base_color[0], 0.1, 0.01);
      EXPECT_NEAR(head->material.base_color[1], 0.3, 0.01);
      EXPECT_NEAR(head->material.base_color[2], 0.9, 0.01);
      const Texture& t = *body->material.texture;
      EXPECT_EQ(t.mime_type, "image/png");
      EXPECT_EQ((texture_size(t)), (std::array<int, 2>{64, 64}));
      EXPECT_EQ(std::string(t.bytes.begin(), t.bytes.end()), *checker) << "the image exactly as Blender wrote it";
      ASSERT_EQ(body->uvs.size(), body->positions.size());
      float lo = 1, hi = 0;
      for (const auto& uv : body->uvs) lo = std::min({lo, uv[0], uv[1]}), hi = std::max({hi, uv[0], uv[1]});
      EXPECT_GE(lo, -1e-4f);
      EXPECT_LE(hi, 1 + 1e-4f);
      EXPECT_GT(hi - lo, 0.9f) << "Smart UV Project spreads the islands over the image";
    }
  }
}

// A character's looks survive segue's .glb: mesh names, materials, the image's bytes, UVs (read
// back through Assimp, as Blender's and three.js's importers see the same glTF fields).
TEST(Scene, ACharactersLooksSurviveTheGlbExport) {
  const std::string dir = test::shared_data() + "/../characters/blockman";
  if (test::shared_data().empty() || !std::filesystem::exists(dir)) GTEST_SKIP() << "no shared blockman";
  for (const char* name : {"blockman.glb", "blockman.fbx"}) {
    SCOPED_TRACE(name);
    auto in = read_scene(dir + "/" + name);
    ASSERT_TRUE(in.ok()) << in.error().to_string();
    Body body{in->meshes, {}, in->bind_positions};
    GltfExportOptions o;
    o.body = &body;
    o.metres_per_unit = 1;
    const std::string out = test::temp_path(std::string("looks_") + name + ".glb");
    ASSERT_TRUE(save_glb(in->skeleton, in->clip, out, o).ok());
    auto back = read_scene(out);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->meshes.size(), in->meshes.size());
    for (std::size_t i = 0; i < in->meshes.size(); ++i) {
      const SkinnedMesh &a = in->meshes[i], &b = back->meshes[i];
      EXPECT_EQ(b.name, a.name);
      EXPECT_TRUE(a.name == "body" || a.name == "head") << a.name << ": the object's name, not its mesh data's";
      EXPECT_EQ(b.material.name, a.material.name);
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(b.material.base_color[k], a.material.base_color[k], 1e-6);
      ASSERT_EQ(!a.material.texture, !b.material.texture);
      if (a.material.texture) {
        EXPECT_EQ(b.material.texture->bytes, a.material.texture->bytes);
      }
      ASSERT_EQ(b.uvs.size(), a.uvs.size());
      ASSERT_EQ(b.positions.size(), a.positions.size());
      float worst = 0;
      for (std::size_t v = 0; v < a.uvs.size(); ++v) worst = std::max({worst, std::fabs(a.uvs[v][0] - b.uvs[v][0]), std::fabs(a.uvs[v][1] - b.uvs[v][1])});
      EXPECT_LT(worst, 1e-6);
    }
  }
}
