// Twist-free retargeting (issue 12): rest maps to rest for every pair of shared skeleton families,
// twist about each bone is the source's, walks stay untwisted on the Geno character, and round
// trips through differently rolled rigs give back the source's local rotations.
#include <algorithm>
#include <cmath>

#include "segue/clip/rebase.h"
#include "segue/io/load.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/retarget.h"
#include "test_util.h"

using namespace segue;

namespace {

struct Rig {
  std::string name;
  Motion motion;
  JointMap map;
};

std::vector<Rig> shared_rigs(const SkeletonDefinition& def) {
  const std::string root = test::shared_data();
  std::vector<Rig> rigs;
  if (root.empty()) return rigs;
  const char* files[] = {"mocap/bandai-namco/dataset-2_walk_normal_001.bvh",
                         "mocap/cmu-iclone/007_02.bvh",
                         "mocap/cmu-iclone/002_01.bvh",
                         "mocap/cmu-fairmotion/01_01.bvh",
                         "mocap/cmu-fairmotion/01_01.amc",
                         "mocap/mixamo-ganimator/Joe_Walk-In-Circle.bvh",
                         "mocap/mixamo-bvh-python/test_freebvh.bvh",
                         "mocap/mocapbank-bvh-python/test_mocapbank.bvh",
                         "mocap/cmu-daz-ganimator-pr17/08_01_trimmed.bvh",
                         "mocap/xia-ganimator/xia_normal.bvh",
                         "characters/geno/Geno_bind.bvh"};
  for (const char* f : files) {
    auto lm = load_motion(root + "/../" + f);  // shared_data() is data/mocap
    EXPECT_TRUE(lm.ok()) << f;
    if (!lm) continue;
    auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, def);
    EXPECT_TRUE(m.ok()) << f << ": " << (m.ok() ? "" : m.error().to_string());
    if (!m) continue;
    rigs.push_back({f, std::move(lm->motion), std::move(m).value()});
  }
  return rigs;
}

const Rig* find_rig(const std::vector<Rig>& rigs, const char* part) {
  for (const Rig& r : rigs)
    if (r.name.find(part) != std::string::npos) return &r;
  return nullptr;
}

double worst_local_difference(const Clip& a, const Clip& b, const std::vector<bool>& which) {
  double worst = 0;
  for (int f = 0; f < std::min(a.num_frames(), b.num_frames()); ++f)
    for (int j = 0; j < a.num_joints(); ++j)
      if (which.empty() || which[j]) worst = std::max(worst, quat_angle_between(a.rotation(f, j), b.rotation(f, j)));
  return worst;
}

RetargetPlan between(const SkeletonDefinition& def, const Rig& s, const Rig& t) { return plan_between(def, s.map, t.motion.skeleton, t.map); }

// Each rig's neutral pose from its own file (what the CLI does for a target file).
std::vector<Quat> own_neutral(const SkeletonDefinition& def, const Rig& r) { return target_neutral_pose(r.motion.skeleton, r.motion.clip, between(def, r, r)); }

}  // namespace

TEST(RetargetTwist, RestMapsToRestForEveryPairOfSharedFamilies) {
  const SkeletonDefinition def = std::move(find_definition("humanoid")).value();
  const auto rigs = shared_rigs(def);
  if (rigs.empty()) GTEST_SKIP() << "shared data absent";
  double worst = 0;
  int pairs = 0;
  for (const Rig& s : rigs) {
    const auto sn = own_neutral(def, s);
    for (const Rig& t : rigs) {
      const RetargetPlan plan = between(def, s, t);
      RetargetOptions o;
      o.source_neutral = sn;
      o.target_neutral = own_neutral(def, t);
      auto mp = match_pose(s.motion.skeleton, s.motion.clip, t.motion.skeleton, plan, o);
      ASSERT_TRUE(mp.ok()) << s.name << " -> " << t.name;
      auto r = retarget(s.motion.skeleton, *mp, t.motion.skeleton, plan, o);
      ASSERT_TRUE(r.ok()) << s.name << " -> " << t.name;
      // The target's bind pose: its neutral local rotations (the identity for a bind file).
      double w = 0;
      for (int j = 0; j < t.motion.skeleton.num_joints(); ++j) w = std::max(w, quat_angle_between(r->clip.rotation(0, j), o.target_neutral[j]));
      EXPECT_LT(w, 1e-6) << s.name << " -> " << t.name << " (radians)";
      worst = std::max(worst, w);
      ++pairs;
    }
  }
  std::printf("rest maps to rest: %d pairs of %zu rigs, largest local rotation off the bind pose %.3g rad\n", pairs, rigs.size(), worst);
}

// Every shared humanoid walk onto Geno and onto the canonical skeleton: joints mapped one to one
// twist as the source does (within 2 degrees on every frame), and the spine, neck and legs stay
// within 30 degrees of the bind pose's twist over the walk (median; the old aim-only method gave
// 86 to 166).
TEST(RetargetTwist, TwistIsTheSourcesAndWalksStayUntwisted) {
  const SkeletonDefinition def = std::move(find_definition("humanoid")).value();
  const auto rigs = shared_rigs(def);
  if (rigs.empty()) GTEST_SKIP() << "shared data absent";
  const Rig* geno = find_rig(rigs, "Geno");
  ASSERT_NE(geno, nullptr);
  const char* walks[] = {"dataset-2_walk_normal_001", "007_02", "Joe_Walk-In-Circle", "xia_normal"};
  const Skeleton canon = def.skeleton();
  for (const Rig& s : rigs) {
    if (s.name.find("Geno") != std::string::npos) continue;
    const bool walk = std::any_of(std::begin(walks), std::end(walks), [&](const char* w) { return s.name.find(w) != std::string::npos; });
    for (int onto = 0; onto < 2; ++onto) {
      const Skeleton& target = onto == 0 ? geno->motion.skeleton : canon;
      const RetargetPlan plan = onto == 0 ? between(def, s, *geno) : plan_onto_definition(def, s.map);
      RetargetOptions o;
      if (onto == 0) o.target_neutral = own_neutral(def, *geno);
      auto r = retarget(s.motion.skeleton, s.motion.clip, target, plan, o);
      ASSERT_TRUE(r.ok()) << s.name;
      EXPECT_LT(r->report.twist_max_deg, 2.0) << s.name << (onto == 0 ? " onto Geno" : " onto the canonical skeleton");
      for (const BoneFidelity& b : r->report.bones)
        if (b.twist_diff_max_deg >= 2.0) std::printf("  %s: %s twists %.2f degrees off the source\n", s.name.c_str(), b.joint.c_str(), b.twist_diff_max_deg);
      if (!walk) continue;
      for (const BoneFidelity& b : r->report.bones) {
        const int t = target.find(b.joint);
        const std::string n = b.joint;
        const bool body = n.find("Spine") != std::string::npos || n.find("Neck") != std::string::npos || n.find("Leg") != std::string::npos;
        if (!body) continue;
        // The median over the walk of |twist| about the bone, against the bind pose.
        int child = -1;
        for (int j = 0; j < target.num_joints() && child < 0; ++j)
          if (target.parent(j) == t) child = j;
        ASSERT_GE(child, 0);
        const Vec3 axis = normalize(target.offset(child), {0, 1, 0});
        std::vector<double> tw;
        for (int f = 0; f < r->clip.num_frames(); ++f) tw.push_back(std::abs(rad_to_deg(twist_about(r->clip.rotation(f, t), axis))));
        std::nth_element(tw.begin(), tw.begin() + static_cast<std::ptrdiff_t>(tw.size() / 2), tw.end());
        EXPECT_LT(tw[tw.size() / 2], 30.0) << s.name << ": " << n << (onto == 0 ? " on Geno" : " on the canonical skeleton");
      }
    }
  }
}

// Source -> Geno -> source gives back the source's local rotations for every mapped joint.
TEST(RetargetTwist, RoundTripsThroughGenoGiveBackTheLocalRotations) {
  const SkeletonDefinition def = std::move(find_definition("humanoid")).value();
  const auto rigs = shared_rigs(def);
  if (rigs.empty()) GTEST_SKIP() << "shared data absent";
  const Rig* geno = find_rig(rigs, "Geno");
  ASSERT_NE(geno, nullptr);
  for (const Rig& s : rigs) {
    if (s.name.find("dataset-2_walk") == std::string::npos && s.name.find("007_02") == std::string::npos) continue;
    RetargetOptions o;
    o.keep_feet = false;  // the support-foot correction keeps each rig's own ground: not invertible
    const auto sn = own_neutral(def, s), gn = own_neutral(def, *geno);
    o.source_neutral = sn;
    o.target_neutral = gn;
    auto there = retarget(s.motion.skeleton, s.motion.clip, geno->motion.skeleton, between(def, s, *geno), o);
    ASSERT_TRUE(there.ok());
    o.source_neutral = gn;
    o.target_neutral = sn;
    auto back = retarget(geno->motion.skeleton, there->clip, s.motion.skeleton, between(def, *geno, s), o);
    ASSERT_TRUE(back.ok());
    // Local rotations come back for joints mapped one to one in the source (mapped, under a mapped
    // parent); below an unmapped source joint (Character Creator's pelvis between hip and thighs,
    // its second neck twist joint) only the world rotation can, as the target has nothing to
    // carry the unmapped joint's own rotation.
    const Skeleton& sk = s.motion.skeleton;
    std::vector<bool> mapped(static_cast<std::size_t>(sk.num_joints()), false), local(mapped.size(), false);
    for (const auto& m : s.map.joints)
      if (m.source >= 0) mapped[m.source] = true;
    int compared = 0;
    for (int j = 0; j < sk.num_joints(); ++j) {
      const int p = sk.parent(j);
      bool chain_inside = false;  // an unmapped source joint on the way to a mapped child
      for (int c = 0; c < sk.num_joints(); ++c)
        if (mapped[c] && sk.parent(c) >= 0 && !mapped[sk.parent(c)])
          for (int a = sk.parent(c); a >= 0 && !mapped[a]; a = sk.parent(a))
            if (sk.parent(a) == j) chain_inside = true;
      local[j] = mapped[j] && (p < 0 || mapped[p]) && !chain_inside;
      compared += local[j];
    }
    const double w = worst_local_difference(back->clip, s.motion.clip, local);
    EXPECT_GE(compared, 15) << s.name;
    std::printf("%s -> Geno -> back: %d joints, largest local rotation difference %.3g rad\n", s.name.c_str(), compared, w);
    // CMU's comes back to 1e-14; Bandai's to 1.4e-6: Bandai's files give every joint position
    // channels, so its bones change direction by up to 3e-7 rad from frame to frame against
    // their rest offsets, and each mapped bone is aimed exactly where the source bone points
    // (Bandai onto its own skeleton is off by the same 3.2e-7 at the hips). A wrong match or a
    // lost roll shows as 0.1 rad and more.
    EXPECT_LT(w, 1e-5) << s.name;
  }
}

// A humanoid whose spine goes straight to the head (no neck, as small rigs have) maps, and
// retargets onto skeletons with one neck joint (the canonical) and two (Geno's Neck, Neck1): the
// neck joints share the rotation from the chest to the head, and are reported as filled.
TEST(RetargetTwist, ARigWithoutANeckMapsAndItsNeckIsFilled) {
  const SkeletonDefinition def = std::move(find_definition("humanoid")).value();
  const Skeleton canon = def.skeleton();
  const int neck = canon.find("Neck"), head = canon.find("Head");
  SkeletonBuilder b;
  std::vector<int> index(static_cast<std::size_t>(canon.num_joints()), -1);
  for (int j = 0; j < canon.num_joints(); ++j) {
    if (j == neck) continue;
    const int p = canon.parent(j) == neck ? canon.parent(neck) : canon.parent(j);
    const Vec3 off = j == head ? canon.offset(neck) + canon.offset(head) : canon.offset(j);
    index[j] = b.add_joint(canon.name(j), p >= 0 ? index[p] : -1, off, canon.layout(j));
  }
  const Skeleton neckless = std::move(b.build()).value();
  // A pose with a bent chest-to-head: the head turned and nodded.
  Clip c(neckless.num_joints(), 2, 1.0 / 30);
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < neckless.num_joints(); ++j) {
      c.rotation(f, j) = quat_identity();
      c.translation(f, j) = neckless.offset(j);
    }
  c.rotation(1, neckless.find("Head")) = quat_from_axis_angle({0.3, 1, 0.2}, 0.6);
  auto m = map_joints(neckless, &c, def);
  ASSERT_TRUE(m.ok()) << m.error().to_string();
  EXPECT_LT(m->joints[def.find("Neck")].source, 0);
  auto r = retarget(neckless, c, canon, plan_onto_definition(def, *m));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->report.filled.size(), 1u);
  EXPECT_EQ(r->report.filled[0].joint, "Neck");
  EXPECT_LT(r->report.max_deg, 1e-9);  // the chest-to-head direction is still exact
  // The neck takes a share of the head's rotation instead of none.
  EXPECT_GT(quat_angle_between(r->clip.rotation(1, neck), quat_identity()), 0.1);
  EXPECT_GT(quat_angle_between(r->clip.rotation(1, head), quat_identity()), 0.1);

  // Without any spine joint the rig is refused, naming what is missing.
  const std::string root = test::shared_data();
  const auto rigs = shared_rigs(def);
  if (rigs.empty()) GTEST_SKIP() << "shared data absent for the Geno half";
  const Rig* geno = find_rig(rigs, "Geno");
  ASSERT_NE(geno, nullptr);
  auto rg = retarget(neckless, c, geno->motion.skeleton, plan_between(def, *m, geno->motion.skeleton, geno->map));
  ASSERT_TRUE(rg.ok());
  std::vector<std::string> filled;
  for (const auto& f : rg->report.filled) filled.push_back(f.joint);
  EXPECT_NE(std::find(filled.begin(), filled.end(), "Neck"), filled.end());
  EXPECT_NE(std::find(filled.begin(), filled.end(), "Neck1"), filled.end());
}

TEST(RetargetTwist, ARigWithoutASpineIsRefusedNamingIt) {
  const SkeletonDefinition def = std::move(find_definition("humanoid")).value();
  const Skeleton canon = def.skeleton();
  // Hips straight to the neck; arms on the neck.
  SkeletonBuilder b;
  std::vector<int> index(static_cast<std::size_t>(canon.num_joints()), -1);
  const int spine = canon.find("Spine"), spine1 = canon.find("Spine1"), chest = canon.find("Chest");
  for (int j = 0; j < canon.num_joints(); ++j) {
    if (j == spine || j == spine1 || j == chest) continue;
    int p = canon.parent(j);
    Vec3 off = canon.offset(j);
    while (p == spine || p == spine1 || p == chest) {
      off += canon.offset(p);
      p = canon.parent(p);
    }
    index[j] = b.add_joint(canon.name(j), p >= 0 ? index[p] : -1, off, canon.layout(j));
  }
  const Skeleton s = std::move(b.build()).value();
  auto m = map_joints(s, nullptr, def);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("Spine or Spine1 or Chest"), std::string::npos) << m.error().message;
}
