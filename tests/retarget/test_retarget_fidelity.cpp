// Fidelity figures on real data: the three versions of CMU 01_01 agree once on the canonical
// skeleton, and planted feet stay planted.
#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/io/load.h"
#include "segue/retarget/retarget.h"
#include "test_util.h"

using namespace segue;

namespace {
struct OnCanon {
  Skeleton skeleton;
  Clip clip;
  double scale;
};
OnCanon onto_canonical(const std::string& path, const SkeletonDefinition& def) {
  auto lm = load_motion(path);
  EXPECT_TRUE(lm.ok()) << path;
  auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, def);
  EXPECT_TRUE(m.ok()) << path;
  auto r = retarget(lm->motion.skeleton, lm->motion.clip, def.skeleton(), plan_onto_definition(def, *m), [] {
    RetargetOptions o;
    o.measure = false;
    return o;
  }());
  EXPECT_TRUE(r.ok());
  return {r->skeleton, r->clip, r->report.scale};
}
}  // namespace

// CMU 01_01 as ASF/AMC (120 fps, 2751 frames), as the 31-joint BVH (120 fps, 2752 frames) and on the
// Character Creator rig (60 fps, 1376 frames): on the canonical skeleton, resampled to 60 fps,
// the bones point the same way. Prints mean and max difference per bone.
TEST(RetargetFidelity, ThreeVersionsOfCmu0101Agree) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  auto def = find_definition("humanoid");
  ASSERT_TRUE(def.ok());
  OnCanon amc = onto_canonical(root + "/cmu-fairmotion/01_01.amc", *def);
  OnCanon bvh = onto_canonical(root + "/cmu-fairmotion/01_01.bvh", *def);
  OnCanon cc = onto_canonical(root + "/cmu-iclone/001_01.bvh", *def);
  amc.clip = clip_resample(amc.clip, 1.0 / 60);
  // The BVH starts with one extra frame (a T-pose reference in CMU's BVH conversions): drop it.
  bvh.clip = clip_resample(clip_slice(bvh.clip, 1, bvh.clip.num_frames()), 1.0 / 60);
  cc.clip = clip_resample(cc.clip, 1.0 / 60);  // 0.016667 s in the file: resample to exact 60 fps
  const Skeleton& s = amc.skeleton;
  const int frames = std::min({amc.clip.num_frames(), bvh.clip.num_frames(), cc.clip.num_frames()});
  ASSERT_GT(frames, 1000);
  struct Acc {
    double sum = 0, max = 0;
  };
  std::vector<Acc> bvh_vs_amc(static_cast<std::size_t>(s.num_joints())), cc_vs_amc(bvh_vs_amc.size());
  auto dir = [&s](const std::vector<Vec3>& p, int j) {
    // The bone from joint j toward its first child (the canonical skeleton's aim order).
    for (int c = j + 1; c < s.num_joints(); ++c)
      if (s.parent(c) == j) return normalize(p[c] - p[j]);
    return Vec3{};
  };
  for (int f = 0; f < frames; ++f) {
    const auto pa = fk_positions(s, amc.clip, f), pb = fk_positions(s, bvh.clip, f), pc = fk_positions(s, cc.clip, f);
    for (int j = 0; j < s.num_joints(); ++j) {
      const Vec3 a = dir(pa, j), b = dir(pb, j), c = dir(pc, j);
      if (length(a) == 0) continue;
      const double ab = rad_to_deg(std::atan2(length(cross(a, b)), dot(a, b))), ac = rad_to_deg(std::atan2(length(cross(a, c)), dot(a, c)));
      auto& x = bvh_vs_amc[j];
      auto& y = cc_vs_amc[j];
      x.sum += ab;
      x.max = std::max(x.max, ab);
      y.sum += ac;
      y.max = std::max(y.max, ac);
    }
  }
  std::printf("CMU 01_01 on the canonical skeleton, %d frames at 60 fps; bone direction difference to the ASF/AMC version (degrees)\n", frames);
  std::printf("%-14s %10s %10s %10s %10s\n", "bone", "BVH mean", "BVH max", "CC mean", "CC max");
  double bvh_mean = 0, cc_mean = 0;
  int n = 0;
  for (int j = 0; j < s.num_joints(); ++j) {
    const auto& x = bvh_vs_amc[j];
    const auto& y = cc_vs_amc[j];
    if (x.max == 0 && y.max == 0) continue;
    std::printf("%-14s %10.2f %10.2f %10.2f %10.2f\n", s.name(j).c_str(), x.sum / frames, x.max, y.sum / frames, y.max);
    bvh_mean += x.sum / frames;
    cc_mean += y.sum / frames;
    ++n;
  }
  bvh_mean /= n;
  cc_mean /= n;
  std::printf("%-14s %10.2f %21.2f\n", "all bones", bvh_mean, cc_mean);
  // The BVH is a conversion of the same AMC (one frame apart in count): nearly identical.
  EXPECT_LT(bvh_mean, 1.0);
  // The Character Creator version went through another retargeting by its exporter (a different
  // rig and rest pose): agreement within a few degrees on average.
  EXPECT_LT(cc_mean, 12.0);
}

// Feet planted in the source stay planted: on frames where a source foot is planted (at the
// ground and still), the retargeted foot's height matches the source foot's scaled height
// within 1% of the target's leg length. Without IK the root follows the support foot and a second
// planted foot is off by what the legs' proportions change at its knee angle; with fix_feet the
// legs reach it.
namespace {
struct FeetFigures {
  double worst = 0, worst_bandai = 0, worst_leg_direction = 0, worst_other_direction = 0;
  std::string worst_file;
};
FeetFigures planted_feet(bool fix_feet) {
  FeetFigures out;
  auto def = find_definition("humanoid");
  const Skeleton target = def->skeleton();
  const int lfoot = def->find("LeftFoot"), rfoot = def->find("RightFoot");
  const double leg = length(target.offset(def->find("LeftLowLeg"))) + length(target.offset(lfoot));
  for (const auto& f : test::shared_files(".bvh")) {
    if (f.find("Crab") != std::string::npos) continue;
    const bool bandai = f.find("bandai-namco") != std::string::npos;
    auto lm = load_motion(f);
    auto m = map_joints(lm->motion.skeleton, &lm->motion.clip, *def);
    EXPECT_TRUE(m.ok());
    RetargetOptions o;
    o.fix_feet = fix_feet;
    auto r = retarget(lm->motion.skeleton, lm->motion.clip, target, plan_onto_definition(*def, *m), o);
    EXPECT_TRUE(r.ok());
    for (const auto& b : r->report.bones) {
      const bool leg_bone = b.joint.find("Leg") != std::string::npos;
      (leg_bone ? out.worst_leg_direction : out.worst_other_direction) = std::max(leg_bone ? out.worst_leg_direction : out.worst_other_direction, b.max_deg);
    }
    const Skeleton& src = lm->motion.skeleton;
    const int sf[2] = {m->joints[lfoot].source, m->joints[rfoot].source};
    const int tf[2] = {lfoot, rfoot};
    const int nf = lm->motion.clip.num_frames();
    std::vector<std::vector<Vec3>> ps(static_cast<std::size_t>(nf)), pt(static_cast<std::size_t>(nf));
    double ground = 1e300;
    for (int fr = 0; fr < nf; ++fr) {
      ps[fr] = fk_positions(src, lm->motion.clip, fr);
      pt[fr] = fk_positions(target, r->clip, fr);
      for (int k = 0; k < 2; ++k) ground = std::min(ground, ps[fr][sf[k]].y);
    }
    const double src_leg = leg / r->report.scale;
    double file_worst = 0;
    for (int fr = 1; fr < nf; ++fr) {
      for (int k = 0; k < 2; ++k) {
        const Vec3 a = ps[fr][sf[k]], b = ps[fr - 1][sf[k]];
        const double speed = length(Vec3{a.x - b.x, 0, a.z - b.z}) / lm->motion.clip.frame_time();
        // Planted: within 3% of the leg of the lowest the foot gets (~2.6 cm on an adult) and
        // slower than 15% of the leg per second (~13 cm/s).
        if (!(a.y - ground < 0.03 * src_leg && speed < 0.15 * src_leg)) continue;
        const double err = std::fabs(pt[fr][tf[k]].y - a.y * r->report.scale) / leg;
        file_worst = std::max(file_worst, err);
        if (bandai) out.worst_bandai = std::max(out.worst_bandai, err);
        if (err > out.worst) {
          out.worst = err;
          out.worst_file = f;
        }
      }
    }
    if (std::getenv("SEGUE_VERBOSE")) std::printf("  %s: %.3f%%\n", f.c_str(), 100 * file_worst);
  }
  return out;
}
}  // namespace

TEST(RetargetFidelity, PlantedFeetStayPlanted) {
  if (test::shared_files(".bvh").empty()) GTEST_SKIP() << "shared data absent";
  const FeetFigures plain = planted_feet(false), ik = planted_feet(true);
  std::printf("planted feet, align: largest height error %.3f%% of leg length (%s); Bandai Namco %.3f%%\n", 100 * plain.worst, plain.worst_file.c_str(),
              100 * plain.worst_bandai);
  std::printf("planted feet, align + fix_feet: largest %.3f%% (%s); leg bones then differ from the source by up to %.2f degrees, other bones %.2g\n",
              100 * ik.worst, ik.worst_file.c_str(), ik.worst_leg_direction, ik.worst_other_direction);
  EXPECT_LT(plain.worst_bandai, 0.01);
  EXPECT_LT(plain.worst, 0.06);
  EXPECT_LT(plain.worst_leg_direction, 0.01);
  EXPECT_LT(ik.worst, 0.01);
  EXPECT_LT(ik.worst_other_direction, 0.01);
}
