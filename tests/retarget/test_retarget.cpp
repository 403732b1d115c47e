// Retargeting: name normalization, definitions, mapping of every shared skeleton family, and the
// fidelity of both methods.
#include "segue/clip/fk.h"
#include "segue/io/bvh.h"
#include "segue/io/load.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/names.h"
#include "segue/retarget/retarget.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;

namespace {
SkeletonDefinition humanoid() { return std::move(find_definition("humanoid")).value(); }

struct Mapped {
  LoadedMotion lm;
  JointMap map;
};
Mapped load_and_map(const std::string& path, const SkeletonDefinition& def) {
  auto lm = load_motion(path);
  EXPECT_TRUE(lm.ok()) << path;
  auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, def);
  EXPECT_TRUE(m.ok()) << path << ": " << (m.ok() ? "" : m.error().to_string());
  return {std::move(lm).value(), m.ok() ? std::move(m).value() : JointMap{}};
}
}  // namespace

TEST(Names, NormalizesExportersConventions) {
  auto known = [](std::string_view b) { return b == "femur" || b == "shldr" || b == "toes" || b == "hand"; };
  struct C {
    const char* in;
    Side side;
    const char* base;
  };
  const C cases[] = {
      {"mixamorig7:LeftUpLeg", Side::Left, "upleg"},
      {"CC_Base_L_Thigh", Side::Left, "thigh"},
      {"Shoulder_L", Side::Left, "shoulder"},
      {"lfemur", Side::Left, "femur"},
      {"rShldr", Side::Right, "shldr"},
      {"LHipJoint", Side::Left, "hipjoint"},
      {"Spine1", Side::Center, "spine1"},
      {"RightHandThumb1", Side::Right, "handthumb1"},
      {"hand.R", Side::Right, "hand"},
      {"lowerback", Side::Center, "lowerback"},
      {"root", Side::Center, "root"},
      {"DEF_BN_Leg_L_11", Side::Left, "leg11"},
      {"Bip01 L Hand", Side::Left, "hand"},
      {"joint_Root", Side::Center, "jointroot"},
      {"L", Side::Center, "l"},
  };
  for (const C& c : cases) {
    const auto n = normalize_joint_name(c.in, known);
    EXPECT_EQ(n.side, c.side) << c.in;
    EXPECT_EQ(n.base, c.base) << c.in;
  }
  EXPECT_EQ(normalize_joint_name("mixamorig:LeftArm").full, "leftarm");
}

TEST(Definitions, ShippedDefinitionsLoad) {
  const SkeletonDefinition h = humanoid();
  EXPECT_EQ(h.joints.size(), 22u);
  EXPECT_TRUE(h.is_humanoid());
  for (const char* seed : {"abdomen", "upperarm", "lowerarm", "upperleg", "lowerleg"}) {
    bool found = false;
    for (const auto& j : h.joints) found = found || std::find(j.synonyms.begin(), j.synonyms.end(), seed) != j.synonyms.end();
    EXPECT_TRUE(found) << seed;
  }
  EXPECT_GE(h.find("LeftUpArm"), 0);  // the 2003 thesis's names are joint names
  EXPECT_GE(h.find("LeftLowLeg"), 0);
  const Skeleton s = h.skeleton();
  EXPECT_EQ(s.num_end_sites(), 5);
  auto back = parse_bvh(write_bvh(bvh_from_motion(s, Clip(s.num_joints(), 1, 1.0 / 30))), "def.bvh");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  auto crab = find_definition("crab");
  ASSERT_TRUE(crab.ok()) << crab.error().to_string();
  EXPECT_EQ(crab->joints.size(), 56u);
}

TEST(Definitions, BadDefinitionsAreRefusedClearly) {
  struct C {
    const char* json;
    const char* message;
  };
  const C cases[] = {
      {"{\"name\": \"x\", \"joints\": [", "invalid JSON"},
      {"[]", "expected a JSON object"},
      {"{\"joints\": [{\"name\": \"a\"}]}", "missing \"name\""},
      {"{\"name\": \"x\", \"joints\": []}", "non-empty array"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\"}, {\"name\": \"b\", \"parent\": \"c\"}]}", "parent 'c' must be defined before it"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\"}, {\"name\": \"a\", \"parent\": \"a\"}]}", "defined twice"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\", \"offset\": [1, 2]}]}", "array of 3 numbers"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\", \"side\": \"up\"}]}", "left, right or center"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\"}, {\"name\": \"b\"}]}", "only the first joint may have no parent"},
      {"{\"name\": []}", "unexpected value"},  // found by fuzz_definition: a wrong type must not throw
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\", \"weight\": \"heavy\"}]}", "unexpected value"},
      {"{\"name\": \"x\", \"joints\": [{\"name\": \"a\", \"weight\": 7e429}]}", "number overflow"},  // found by fuzz_definition
  };
  for (const C& c : cases) {
    auto r = parse_definition(c.json, "bad.json");
    ASSERT_FALSE(r.ok()) << c.json;
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().file, "bad.json");
  }
  auto r = parse_definition("{\n  \"name\": \"x\",\n  \"joints\": [,]\n}", "bad.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().line, 3);
  EXPECT_FALSE(find_definition("no-such-definition").ok());
}

// The expected mapping per shared skeleton family: every canonical joint, limb and side.
TEST(JointMapping, EverySharedHumanoidFamilyMapsCorrectly) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const SkeletonDefinition def = humanoid();
  const std::vector<std::string> order = {"Hips",       "Spine",    "Spine1",      "Chest",       "Neck",        "Head",      "LeftCollar", "LeftUpArm",
                                          "LeftLowArm", "LeftHand", "RightCollar", "RightUpArm",  "RightLowArm", "RightHand", "LeftUpLeg",  "LeftLowLeg",
                                          "LeftFoot",   "LeftToe",  "RightUpLeg",  "RightLowLeg", "RightFoot",   "RightToe"};
  struct Family {
    const char* file;
    std::vector<const char*> expected;  // in `order`; "" = the source lacks it
  };
  const Family families[] = {
      {"bandai-namco/dataset-2_walk_normal_001.bvh",
       {"Hips",       "Spine",      "",       "Chest",      "Neck",       "Head",   "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "Shoulder_R",
        "UpperArm_R", "LowerArm_R", "Hand_R", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L",     "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}},
      {"cmu-iclone/001_01.bvh",
       {"CC_Base_Hip",        "CC_Base_Waist",      "CC_Base_Spine01",   "CC_Base_Spine02",  "CC_Base_NeckTwist01", "CC_Base_Head",
        "CC_Base_L_Clavicle", "CC_Base_L_Upperarm", "CC_Base_L_Forearm", "CC_Base_L_Hand",   "CC_Base_R_Clavicle",  "CC_Base_R_Upperarm",
        "CC_Base_R_Forearm",  "CC_Base_R_Hand",     "CC_Base_L_Thigh",   "CC_Base_L_Calf",   "CC_Base_L_Foot",      "CC_Base_L_ToeBase",
        "CC_Base_R_Thigh",    "CC_Base_R_Calf",     "CC_Base_R_Foot",    "CC_Base_R_ToeBase"}},
      {"cmu-iclone/002_01.bvh",  // RL_BoneRoot above the hips, Z up inside
       {"CC_Base_Hip",        "CC_Base_Waist",      "CC_Base_Spine01",   "CC_Base_Spine02",  "CC_Base_NeckTwist01", "CC_Base_Head",
        "CC_Base_L_Clavicle", "CC_Base_L_Upperarm", "CC_Base_L_Forearm", "CC_Base_L_Hand",   "CC_Base_R_Clavicle",  "CC_Base_R_Upperarm",
        "CC_Base_R_Forearm",  "CC_Base_R_Hand",     "CC_Base_L_Thigh",   "CC_Base_L_Calf",   "CC_Base_L_Foot",      "CC_Base_L_ToeBase",
        "CC_Base_R_Thigh",    "CC_Base_R_Calf",     "CC_Base_R_Foot",    "CC_Base_R_ToeBase"}},
      {"cmu-fairmotion/01_01.bvh",
       {"Hips",     "LowerBack",    "Spine",     "Spine1",    "Neck",    "Head",     "LeftShoulder", "LeftArm",    "LeftForeArm", "LeftHand",  "RightShoulder",
        "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",  "RightUpLeg", "RightLeg",    "RightFoot", "RightToeBase"}},
      {"cmu-fairmotion/01_01.amc",
       {"root",     "lowerback", "upperback", "thorax", "lowerneck", "head",  "lclavicle", "lhumerus", "lradius", "lwrist", "rclavicle",
        "rhumerus", "rradius",   "rwrist",    "lfemur", "ltibia",    "lfoot", "ltoes",     "rfemur",   "rtibia",  "rfoot",  "rtoes"}},
      {"mixamo-ganimator/Joe_Walk-In-Circle.bvh",
       {"mixamorig7:Hips",          "mixamorig7:Spine",        "mixamorig7:Spine1",       "mixamorig7:Spine2",      "mixamorig7:Neck",
        "mixamorig7:Head",          "mixamorig7:LeftShoulder", "mixamorig7:LeftArm",      "mixamorig7:LeftForeArm", "mixamorig7:LeftHand",
        "mixamorig7:RightShoulder", "mixamorig7:RightArm",     "mixamorig7:RightForeArm", "mixamorig7:RightHand",   "mixamorig7:LeftUpLeg",
        "mixamorig7:LeftLeg",       "mixamorig7:LeftFoot",     "mixamorig7:LeftToeBase",  "mixamorig7:RightUpLeg",  "mixamorig7:RightLeg",
        "mixamorig7:RightFoot",     "mixamorig7:RightToeBase"}},
      {"mixamo-bvh-python/test_freebvh.bvh",
       {"mixamorig:Hips",         "mixamorig:Spine",     "mixamorig:Spine1",      "mixamorig:Spine2",      "mixamorig:Neck",          "mixamorig:Head",
        "mixamorig:LeftShoulder", "mixamorig:LeftArm",   "mixamorig:LeftForeArm", "mixamorig:LeftHand",    "mixamorig:RightShoulder", "mixamorig:RightArm",
        "mixamorig:RightForeArm", "mixamorig:RightHand", "mixamorig:LeftUpLeg",   "mixamorig:LeftLeg",     "mixamorig:LeftFoot",      "mixamorig:LeftToeBase",
        "mixamorig:RightUpLeg",   "mixamorig:RightLeg",  "mixamorig:RightFoot",   "mixamorig:RightToeBase"}},
      {"mocapbank-bvh-python/test_mocapbank.bvh",
       {"Hips",          "Chest",      "",           "Chest2",  "Neck",     "Head",      "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",  "RightCollar",
        "RightShoulder", "RightElbow", "RightWrist", "LeftHip", "LeftKnee", "LeftAnkle", "",           "RightHip",     "RightKnee", "RightAnkle", ""}},
      {"cmu-daz-ganimator-pr17/08_01_trimmed.bvh",
       {"hip",    "abdomen",  "",      "chest",  "neck",  "head",  "lCollar", "lShldr", "lForeArm", "lHand", "rCollar",
        "rShldr", "rForeArm", "rHand", "lThigh", "lShin", "lFoot", "",        "rThigh", "rShin",    "rFoot", ""}},
      {"xia-ganimator/xia_normal.bvh",
       {"Hips",     "LowerBack",    "Spine",     "Spine1",    "Neck",    "Head",     "LeftShoulder", "LeftArm",    "LeftForeArm", "LeftHand",  "RightShoulder",
        "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",  "RightUpLeg", "RightLeg",    "RightFoot", "RightToeBase"}},
  };
  for (const Family& fam : families) {
    const Mapped m = load_and_map(root + "/" + fam.file, def);
    ASSERT_EQ(m.map.joints.size(), def.joints.size()) << fam.file;
    for (std::size_t i = 0; i < order.size(); ++i) {
      const int d = def.find(order[i]);
      const int s = m.map.joints[d].source;
      EXPECT_EQ(s >= 0 ? m.lm.motion.skeleton.name(s) : std::string(), fam.expected[i]) << fam.file << ": " << order[i];
      if (s >= 0) {
        EXPECT_GT(m.map.joints[d].confidence, 0.4);
      }
    }
    // The one feet finder agrees with the map on every family (by name or through it).
    const BodyJoints body = find_body_joints(m.lm.motion.skeleton, &m.lm.motion.clip, def);
    const auto name = [&](int j) { return j >= 0 ? m.lm.motion.skeleton.name(j) : std::string(); };
    EXPECT_EQ(name(body.left_foot), fam.expected[16]) << fam.file;
    EXPECT_EQ(name(body.right_foot), fam.expected[20]) << fam.file;
    EXPECT_EQ(name(body.hips), fam.expected[0]) << fam.file;
  }
}

TEST(JointMapping, CrabIsRefusedByTheHumanoidAndMapsOntoTheCrab) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  auto lm = load_motion(root + "/truebones-ganimator/Crab-dance-long.bvh");
  ASSERT_TRUE(lm.ok());
  auto h = map_joints(lm->motion.skeleton, &lm->motion.clip, humanoid());
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.error().message.find("cannot map"), std::string::npos);
  EXPECT_NE(h.error().message.find("LeftUpLeg"), std::string::npos);
  auto crab = find_definition("crab");
  auto c = map_joints(lm->motion.skeleton, &lm->motion.clip, *crab);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_EQ(c->num_mapped(), 56);
  EXPECT_TRUE(c->warnings.empty()) << c->warnings[0];
  auto r = retarget(lm->motion.skeleton, lm->motion.clip, crab->skeleton(), plan_onto_definition(*crab, *c));
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->report.max_deg, 0.01);
}

TEST(JointMapping, SampleHumanoidMapsAndALeftRightSwapIsAnError) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs()[0], 30);
  auto ok = map_joints(s, &c, humanoid());
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_EQ(ok->num_mapped(), 21);  // no Spine1
  // The same skeleton with Left and Right exchanged in every name.
  SkeletonBuilder b;
  for (int j = 0; j < s.num_joints(); ++j) {
    std::string n = s.name(j);
    if (n.rfind("Left", 0) == 0)
      n = "Right" + n.substr(4);
    else if (n.rfind("Right", 0) == 0)
      n = "Left" + n.substr(5);
    b.add_joint(n, s.parent(j), s.offset(j), s.layout(j));
  }
  for (const EndSite& e : s.end_sites()) b.add_end_site(e.parent, e.offset, e.slot);
  const Skeleton swapped = std::move(b.build()).value();
  auto bad = map_joints(swapped, &c, humanoid());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("left/right swap"), std::string::npos) << bad.error().message;
  // An override file fixes it by hand (and a bad override is refused).
  MapOverrides o;
  for (const char* part : {"UpLeg", "LowLeg", "Foot", "Toe", "Collar", "UpArm", "LowArm", "Hand"}) {
    const std::map<std::string, std::string> names = {{"UpLeg", "Hip"},     {"LowLeg", "Knee"},    {"Foot", "Ankle"},   {"Toe", "Toe"},
                                                      {"Collar", "Collar"}, {"UpArm", "Shoulder"}, {"LowArm", "Elbow"}, {"Hand", "Wrist"}};
    o[std::string("Left") + part] = "Right" + names.at(part);
    o[std::string("Right") + part] = "Left" + names.at(part);
  }
  auto fixed = map_joints(swapped, &c, humanoid(), o);
  ASSERT_TRUE(fixed.ok()) << fixed.error().to_string();
  EXPECT_EQ(fixed->joints[humanoid().find("LeftUpLeg")].method, MapMethod::Override);
  MapOverrides wrong{{"LeftUpLeg", std::string("NoSuchJoint")}};
  EXPECT_FALSE(map_joints(s, &c, humanoid(), wrong).ok());
}

// Method align on every shared humanoid file: every mapped bone points where the source bone
// points, on every frame.
TEST(Retarget, AlignMatchesSourceBoneDirectionsOnEverySharedHumanoidFile) {
  const auto files = test::shared_files(".bvh");
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  const SkeletonDefinition def = humanoid();
  const Skeleton target = def.skeleton();
  double worst = 0;
  int n = 0;
  for (const auto& f : files) {
    if (f.find("Crab") != std::string::npos) continue;
    const Mapped m = load_and_map(f, def);
    auto r = retarget(m.lm.motion.skeleton, m.lm.motion.clip, target, plan_onto_definition(def, m.map));
    ASSERT_TRUE(r.ok()) << f;
    EXPECT_LT(r->report.max_deg, 0.01) << f;
    EXPECT_GE(r->report.bones.size(), 13u) << f;
    worst = std::max(worst, r->report.max_deg);
    ++n;
  }
  std::printf("align: %d files, largest bone direction error %.3g degrees\n", n, worst);
}

// Method lengths keeps the source's joint angles exactly where nothing was folded in between.
TEST(Retarget, LengthsReproducesTheSourceAngles) {
  const Skeleton s = sample_humanoid();
  const Clip c = generate_locomotion(s, builtin_sample_specs()[2], 30);
  const SkeletonDefinition def = humanoid();
  auto m = map_joints(s, &c, def);
  ASSERT_TRUE(m.ok());
  auto r = retarget(s, c, def.skeleton(), plan_onto_definition(def, *m), [] {
    RetargetOptions o;
    o.method = RetargetMethod::Lengths;
    return o;
  }());
  ASSERT_TRUE(r.ok());
  int compared = 0;
  for (std::size_t d = 0; d < def.joints.size(); ++d) {
    const int sj = m->joints[d].source, p = def.joints[d].parent;
    if (sj < 0 || p < 0 || m->joints[p].source != s.parent(sj)) continue;
    for (int f = 0; f < c.num_frames(); ++f) EXPECT_LT(quat_angle_between(r->clip.rotation(f, static_cast<int>(d)), c.rotation(f, sj)), 1e-12);
    // and the bone keeps the definition's length
    EXPECT_NEAR(length(r->skeleton.offset(static_cast<int>(d))), length(def.joints[d].offset), 1e-12);
    ++compared;
  }
  EXPECT_GE(compared, 15);
}

// canonical -> Mixamo rig -> canonical reproduces the motion.
TEST(Retarget, RoundTripThroughAMixamoRig) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const SkeletonDefinition def = humanoid();
  const Skeleton canon = def.skeleton();
  // A canonical motion: the built-in walk retargeted onto the canonical skeleton.
  const Skeleton s = sample_humanoid();
  const Clip walk = generate_locomotion(s, builtin_sample_specs()[2], 30);
  auto sm = map_joints(s, &walk, def);
  auto c0 = retarget(s, walk, canon, plan_onto_definition(def, *sm));
  ASSERT_TRUE(c0.ok());
  auto canon_map = map_joints(canon, &c0->clip, def);
  ASSERT_TRUE(canon_map.ok()) << canon_map.error().to_string();
  auto mix = load_motion(root + "/mixamo-bvh-python/test_freebvh.bvh");
  auto mix_map = map_joints(mix->motion.skeleton, &mix->motion.clip, def);
  ASSERT_TRUE(mix_map.ok());
  // Without the feet correction the translation round-trips exactly too (the correction keeps
  // each rig's support foot on its own ground, which is not an invertible map).
  // Each rig's neutral pose from its own file, the same both ways.
  RetargetOptions exact;
  exact.keep_feet = false;
  const RetargetPlan there = plan_between(def, *canon_map, mix->motion.skeleton, *mix_map), back_plan = plan_between(def, *mix_map, canon, *canon_map);
  const auto canon_neutral = target_neutral_pose(canon, c0->clip, back_plan), mix_neutral = target_neutral_pose(mix->motion.skeleton, mix->motion.clip, there);
  exact.source_neutral = canon_neutral;
  exact.target_neutral = mix_neutral;
  auto to_mix = retarget(canon, c0->clip, mix->motion.skeleton, there, exact);
  ASSERT_TRUE(to_mix.ok());
  exact.source_neutral = mix_neutral;
  exact.target_neutral = canon_neutral;
  auto back = retarget(mix->motion.skeleton, to_mix->clip, canon, back_plan, exact);
  ASSERT_TRUE(back.ok());
  double worst = 0;
  for (int f = 0; f < walk.num_frames(); ++f)
    for (int j = 0; j < canon.num_joints(); ++j)
      if (canon_map->joints[j].source >= 0) worst = std::max(worst, quat_angle_between(back->clip.rotation(f, j), c0->clip.rotation(f, j)));
  std::printf("round trip canonical -> Mixamo -> canonical: largest rotation difference %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-6) << "radians";
  const Vec3 d = back->clip.translation(100, 0) - c0->clip.translation(100, 0);
  EXPECT_LT(length(d), 1e-6);
}
