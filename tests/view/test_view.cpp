// The viewer's camera and draw lists (no GL).
#include <cmath>
#include <filesystem>

#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "segue/sample/locomotion.h"
#include "segue/view/camera.h"
#include "segue/view/framing.h"
#include "segue/view/scene.h"
#include "test_util.h"

using namespace segue;

TEST(ViewCamera, ProjectsTheTargetToTheCentreAndFollowsByMode) {
  Camera c;
  c.mode = CameraMode::Fixed;
  c.target = {10, 50, -20};
  c.distance = 300;
  double x = 0, y = 0;
  ASSERT_TRUE(c.project(c.target, 640, 360, x, y));
  EXPECT_NEAR(x, 320, 1e-3);
  EXPECT_NEAR(y, 180, 1e-3);
  // A point above the target is above the centre (y down in pixels).
  ASSERT_TRUE(c.project(c.target + Vec3{0, 10, 0}, 640, 360, x, y));
  EXPECT_LT(y, 180);
  EXPECT_FALSE(c.project(c.eye() + (c.eye() - c.target), 640, 360, x, y));  // behind the camera
  // The ray through a projected ground point comes back to it.
  {
    const Vec3 g{30, 0, -5};
    ASSERT_TRUE(c.project(g, 640, 360, x, y));
    Vec3 back;
    ASSERT_TRUE(c.ground_point(x, y, 640, 360, back));
    EXPECT_NEAR(length(back - g), 0, 1e-3);
  }
  // Fixed ignores the root; track moves with it; glue stays put and turns.
  c.follow({100, 0, 0});
  EXPECT_NEAR(c.target.x, 10, 1e-12);
  c.mode = CameraMode::Track;
  const Vec3 rel = c.eye() - c.target;
  c.follow({100, 90, 5});
  EXPECT_NEAR(length(c.eye() - c.target - rel), 0, 1e-9);
  EXPECT_NEAR(c.target.x, 100, 1e-12);
  c.mode = CameraMode::Glue;
  c.follow({100, 90, 5});
  const Vec3 eye = c.eye();
  c.follow({300, 90, 5});
  EXPECT_NEAR(length(c.eye() - eye), 0, 1e-9);
  ASSERT_TRUE(c.project({300, 90, 5}, 640, 360, x, y));
  EXPECT_NEAR(x, 320, 1e-3);
  // Framing a box puts all of it in view.
  c.mode = CameraMode::Fixed;
  c.frame_box({-100, 0, -100}, {100, 180, 100});
  for (double cx : {-100.0, 100.0})
    for (double cy : {0.0, 180.0})
      for (double cz : {-100.0, 100.0}) {
        ASSERT_TRUE(c.project({cx, cy, cz}, 640, 360, x, y));
        EXPECT_GE(x, 0);
        EXPECT_LE(x, 640);
        EXPECT_GE(y, 0);
        EXPECT_LE(y, 360);
      }
  const double before = c.distance;
  c.zoom(2);
  EXPECT_LT(c.distance, before);
  c.reset();
  EXPECT_EQ(c.target.x, 0);
}

TEST(ViewScene, DrawListsFitTheSkeletonAndMarkContacts) {
  const Skeleton s = sample_humanoid();
  const auto specs = builtin_sample_specs();
  Character walk = Character::make("walk", s, generate_locomotion(s, specs.front(), 30));
  EXPECT_GE(walk.feet[0], 0);
  EXPECT_GE(walk.feet[1], 0);
  EXPECT_NEAR(walk.height, 1.7, 0.2);  // the sample humanoid, in centimetres, converted to metres
  EXPECT_NEAR(walk.source_metres_per_unit, 0.01, 1e-12);
  ASSERT_EQ(walk.contacts.size(), static_cast<std::size_t>(walk.clip.num_frames()));
  int in_contact = 0;
  for (auto b : walk.contacts) in_contact += (b & 1) + ((b >> 1) & 1);
  EXPECT_GT(in_contact, walk.clip.num_frames() / 2);  // walking: usually a foot down
  SceneOptions o;
  o.highlight_character = 0;
  o.highlight_joint = walk.feet[0];
  o.body = false;  // capsules: the skeleton itself
  const DrawList d = build_draw_list({walk}, {10}, o);
  EXPECT_GE(d.bones.size(), static_cast<std::size_t>(s.num_joints() - 2));
  EXPECT_GE(d.balls.size(), static_cast<std::size_t>(s.num_joints()));
  int highlighted = 0;
  for (const auto& b : d.bones) {
    EXPECT_GT(b.radius, 0);
    EXPECT_LE(b.radius, 0.035 * walk.height + 1e-6);
    highlighted += b.color.g == o.highlight.g && b.color.r == o.highlight.r;
  }
  EXPECT_GE(highlighted, 1);  // the shin -> foot bone (and a foot -> end site bone where there is one)
  EXPECT_LE(highlighted, 2);
  EXPECT_EQ(d.lines.size(), static_cast<std::size_t>(walk.clip.num_frames() - 1));  // the root trajectory
  EXPECT_NEAR(d.grid_step, 1 / walk.metres_per_unit, 1e-9);
  // Joint positions equal forward kinematics plus the offset.
  walk.offset = {5, 0, 0};
  const auto p = joint_positions(walk, 10);
  const auto q = fk_positions(s, generate_locomotion(s, specs.front(), 30), 10);
  for (std::size_t j = 0; j < p.size(); ++j) EXPECT_NEAR(length(p[j] - (q[j] * 0.01 + Vec3{5, 0, 0})), 0, 1e-9);
  EXPECT_EQ(walk.frame_at(-1), 0);
  EXPECT_EQ(walk.frame_at(1e9), walk.clip.num_frames() - 1);
  EXPECT_EQ(walk.frame_at(1.0), 30);
}

// Every skeleton family of the shared data gets feet and a body-sized draw list.
TEST(ViewScene, SharedSkeletonFamiliesFindTheirFeet) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  int checked = 0;
  std::map<std::string, int> per_folder;  // a few files of every source
  for (const auto& f : test::shared_files(".bvh")) {
    if (per_folder[std::filesystem::path(f).parent_path().string()]++ >= 3) continue;
    auto m = load_motion(f);
    if (!m) continue;
    const Character c = Character::make(f, m->motion.skeleton, m->motion.clip);
    if (f.find("truebones") == std::string::npos) {  // Truebones holds animals: crabs have no left foot
      EXPECT_GE(c.feet[0], 0) << f;
      EXPECT_GE(c.feet[1], 0) << f;
    }
    SceneOptions capsules;
    capsules.body = false;
    const DrawList d = build_draw_list({c}, {0}, capsules);
    EXPECT_GT(d.bones.size(), 5u) << f;
    // With bodies: one skinned mannequin, every vertex near the posed skeleton.
    const DrawList b = build_draw_list({c}, {0}, {});
    ASSERT_EQ(b.skins.size(), 1u) << f;
    ASSERT_EQ(b.skins[0].palette.size(), static_cast<std::size_t>(12 * c.skeleton.num_joints())) << f;
    const SkinnedMesh& mesh = b.skins[0].meshes->front();
    const auto verts = skin_positions(mesh, b.skins[0].palette);
    const auto joints = joint_positions(c, 0);
    double far = 0;
    for (std::size_t v = 0; v < verts.size(); v += 7) {
      double nearest = 1e300;
      for (int j = 1; j < c.skeleton.num_joints(); ++j)
        if (const int p = c.skeleton.parent(j); p >= 0 && !(c.body != 0 && p == 0)) {
          const Vec3 a = joints[p], e = joints[j], ab = e - a;
          const double t = std::clamp(dot(verts[v] - a, ab) / std::max(1e-12, dot(ab, ab)), 0.0, 1.0);
          nearest = std::min(nearest, length(verts[v] - (a + ab * t)));
        }
      far = std::max(far, nearest / c.height);
    }
    // (Truebones' crab is wide and low: its height is no measure of its limbs' thickness.)
    if (f.find("truebones") == std::string::npos) {
      EXPECT_LT(far, 0.2) << f << ": a mannequin vertex strays from the skeleton (fraction of the height)";
    }
    // Cameras follow, and trajectories trace, the joint that travels: the body joint's world
    // position is FK's, and over the clip it moves (Bandai dataset 2's joint_Root stays at the
    // origin while Hips walk off; following joint 0 left the character out of the picture).
    const int last = c.clip.num_frames() - 1;
    const auto p0 = joint_positions(c, 0), p1 = joint_positions(c, last);
    EXPECT_LT(length(c.body_position(0) - p0[c.body]), 1e-9) << f;
    EXPECT_LT(length(c.body_position(last) - p1[c.body]), 1e-9) << f;
    if (f.find("bandai") != std::string::npos) {
      // dataset 2 keeps joint_Root at the origin (Hips travel); dataset 1 moves joint_Root itself.
      if (f.find("dataset-2") != std::string::npos) {
        EXPECT_EQ(c.skeleton.name(c.body), "Hips") << f;
      }
      EXPECT_GT(length(c.body_position(last) - c.body_position(0)), 1.0) << f;  // metres walked
    }
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// The track camera (what `segue render` uses by default) keeps every joint of the body inside the
// picture on every frame of one file per shared rig family: feet above the bottom edge (they sat
// on or under it for Bandai clips), heads and tails below the top.
TEST(ViewCamera, TheTrackCameraKeepsTheBodyInsideThePicture) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const char* files[] = {"bandai-namco/dataset-1_walk_normal_001.bvh",
                         "bandai-namco/dataset-2_run_normal_001.bvh",
                         "cmu-iclone/001_01.bvh",
                         "cmu-fairmotion/01_01.amc",
                         "mixamo-ganimator/Joe_Walk-In-Circle.bvh",
                         "xia-ganimator/xia_normal.bvh",
                         "truebones-ganimator/Crab-dance-long.bvh"};
  const int w = 640, h = 360;
  for (const char* f : files) {
    if (!std::filesystem::exists(root + "/" + f)) continue;
    auto lm = load_motion(root + "/" + f);
    ASSERT_TRUE(lm.ok()) << f;
    const std::vector<Character> cs{Character::make(f, lm->motion.skeleton, lm->motion.clip)};
    const Character& c = cs[0];
    Camera cam = initial_camera(cs, CameraMode::Track, 0, static_cast<double>(w) / h);
    double worst_bottom = 0, worst_top = h;
    for (int fr = 0; fr < c.clip.num_frames(); fr += 5) {
      follow_group(cam, cs, {fr});
      const auto p = joint_positions(c, fr);
      for (std::size_t j = c.body != 0 ? 1 : 0; j < p.size(); ++j) {
        double x = 0, y = 0;
        ASSERT_TRUE(cam.project(p[j], w, h, x, y)) << f << " frame " << fr << ": joint behind the camera";
        EXPECT_GE(x, 0) << f << " frame " << fr << " joint " << c.skeleton.name(static_cast<int>(j));
        EXPECT_LE(x, w) << f << " frame " << fr << " joint " << c.skeleton.name(static_cast<int>(j));
        worst_bottom = std::max(worst_bottom, y);
        worst_top = std::min(worst_top, y);
      }
    }
    std::printf("%-45s joints between rows %.0f and %.0f of %d\n", f, worst_top, worst_bottom, h);
    EXPECT_LT(worst_bottom, 0.97 * h) << f << ": a foot at the bottom edge";
    EXPECT_GT(worst_top, 0.0) << f << ": past the top edge";
  }
}
