#include "segue/sample/locomotion.h"

#include <algorithm>
#include <cmath>

#include "segue/clip/fk.h"

namespace segue {

namespace {

constexpr double kThigh = 45, kShin = 44, kAnkleHeight = 8, kHipSide = 9, kHipDrop = 5;
constexpr double kFootSide = 10;  // half the distance between the feet's plants

struct GaitParams {
  double cadence;                 // steps per second (two steps per stride)
  double duty;                    // share of a stride a foot is on the ground
  double height;                  // mean height of the Hips joint
  double bob;                     // height oscillation amplitude (walk: highest at mid-stance; run: lowest)
  double clearance;               // swing foot peak height
  double arm_swing, elbow, lean;  // radians
};

GaitParams params_for(Gait g) {
  switch (g) {
    case Gait::Run:
      return {2.8, 0.35, 90, 3.0, 16, 0.55, 1.4, 0.14};
    case Gait::Walk:
      return {1.8, 0.60, 93, 1.5, 8, 0.30, 0.25, 0.03};
    case Gait::Idle:
      break;
  }
  return {0, 1, 95.5, 0, 0, 0.03, 0.15, 0.0};
}

Quat yaw(double a) { return quat_from_axis_index(1, a); }
Quat pitch(double a) { return quat_from_axis_index(0, a); }
Quat roll(double a) { return quat_from_axis_index(2, a); }

// World rotation whose -Y axis points along `down` and whose +Z leans toward `forward`
// (the rest frame of a leg bone, which points along -Y with the knee bending toward +Z).
Quat frame_from_down(Vec3 down, Vec3 forward) {
  const Vec3 y = -normalize(down, Vec3{0, -1, 0}) * 1.0;
  Vec3 z = forward - y * dot(forward, y);
  z = normalize(z, Vec3{0, 0, 1});
  const Vec3 x = cross(y, z);
  Mat3 m{{{x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z}}};
  return quat_from_mat3(m);
}

struct Path {
  double speed, turn;
  double heading(double t) const { return turn * t; }
  Vec3 position(double t) const {
    if (std::fabs(turn) < 1e-9) return {0, 0, speed * t};
    const double th = turn * t;
    return {speed / turn * (1 - std::cos(th)), 0, speed / turn * std::sin(th)};
  }
};

struct Plant {
  Vec3 pos;
  double yaw;
};

// Foot `side` (0 left, 1 right): stance k covers [(k + side/2) T, (k + side/2) T + duty T).
Plant plant(const Path& path, const GaitParams& g, int side, int k) {
  const double T = g.cadence > 0 ? 2.0 / g.cadence : 1.0;
  const double mid = (k + 0.5 * side) * T + 0.5 * g.duty * T;
  const double h = path.heading(mid);
  const Vec3 lateral = quat_rotate(yaw(h), Vec3{side == 0 ? kFootSide : -kFootSide, 0, 0});
  return {path.position(mid) + lateral, h};
}

struct FootState {
  Vec3 pos;  // ground point under the ankle
  double yaw;
  double lift;  // 0 planted .. 1 mid-swing
  bool planted;
};

FootState foot_at(const Path& path, const GaitParams& g, int side, double t) {
  if (g.cadence <= 0) {
    const Plant p{quat_rotate(yaw(0), Vec3{side == 0 ? kFootSide : -kFootSide, 0, 0}), 0};
    return {p.pos, p.yaw, 0, true};
  }
  const double T = 2.0 / g.cadence;
  const double u = t / T - 0.5 * side;  // strides since this foot's stance 0 began
  const int k = static_cast<int>(std::floor(u));
  const double ph = u - k;
  if (ph < g.duty) {
    const Plant p = plant(path, g, side, k);
    return {p.pos, p.yaw, 0, true};
  }
  const double s = (ph - g.duty) / (1 - g.duty);  // swing progress 0..1
  const Plant a = plant(path, g, side, k), b = plant(path, g, side, k + 1);
  const double e = s * s * (3 - 2 * s);
  Vec3 p = lerp(a.pos, b.pos, e);
  p.y = g.clearance * std::sin(kPi * s);
  return {p, a.yaw + (b.yaw - a.yaw) * e, std::sin(kPi * s), false};
}

}  // namespace

std::vector<LocomotionSpec> builtin_sample_specs() {
  return {
      {"walk", Gait::Walk, 110, 0, 8},
      {"run", Gait::Run, 300, 0, 5},
      {"walk_turn_left", Gait::Walk, 100, 0.45, 8},
      {"walk_turn_right", Gait::Walk, 100, -0.45, 8},
      {"idle", Gait::Idle, 0, 0, 6},
  };
}

Skeleton sample_humanoid() {
  SkeletonBuilder b;
  const ChannelLayout root = layout_position_rotation(EulerOrder::ZXY);
  const ChannelLayout rot = layout_rotation(EulerOrder::ZXY);
  const int hips = b.add_joint("Hips", -1, {0, 95.5, 0}, root);
  const int spine = b.add_joint("Spine", hips, {0, 10, 0}, rot);
  const int chest = b.add_joint("Chest", spine, {0, 15, 0}, rot);
  const int neck = b.add_joint("Neck", chest, {0, 22, 0}, rot);
  const int head = b.add_joint("Head", neck, {0, 9, 1}, rot);
  b.add_end_site(head, {0, 18, 0});
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1 : -1;
    const std::string p = side == 0 ? "Left" : "Right";
    const int collar = b.add_joint(p + "Collar", chest, {3 * s, 18, 0}, rot);
    const int shoulder = b.add_joint(p + "Shoulder", collar, {14 * s, 0, 0}, rot);
    const int elbow = b.add_joint(p + "Elbow", shoulder, {28 * s, 0, 0}, rot);
    const int wrist = b.add_joint(p + "Wrist", elbow, {25 * s, 0, 0}, rot);
    b.add_end_site(wrist, {16 * s, 0, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1 : -1;
    const std::string p = side == 0 ? "Left" : "Right";
    const int hip = b.add_joint(p + "Hip", hips, {kHipSide * s, -kHipDrop, 0}, rot);
    const int knee = b.add_joint(p + "Knee", hip, {0, -kThigh, 0}, rot);
    const int ankle = b.add_joint(p + "Ankle", knee, {0, -kShin, 0}, rot);
    const int toe = b.add_joint(p + "Toe", ankle, {0, -kAnkleHeight, 13}, rot);
    b.add_end_site(toe, {0, 0, 7});
  }
  return std::move(b.build()).value();  // fixed, valid structure
}

std::vector<std::array<bool, 2>> locomotion_contacts(const LocomotionSpec& spec, double fps, int num_frames) {
  const GaitParams g = params_for(spec.gait);
  const Path path{spec.speed, spec.turn_rate};
  std::vector<std::array<bool, 2>> out(static_cast<std::size_t>(num_frames));
  for (int f = 0; f < num_frames; ++f)
    for (int side = 0; side < 2; ++side) out[f][side] = foot_at(path, g, side, f / fps).planted;
  return out;
}

Clip generate_locomotion(const Skeleton& sk, const LocomotionSpec& spec, double fps) {
  const GaitParams g = params_for(spec.gait);
  const Path path{spec.speed, spec.turn_rate};
  const int nf = std::max(1, static_cast<int>(std::lround(spec.seconds * fps)));
  const int nj = sk.num_joints();
  Clip clip(nj, nf, 1.0 / fps);
  const double T = g.cadence > 0 ? 2.0 / g.cadence : 4.0;  // idle: a slow 4 s weight shift
  const int hips = sk.find("Hips"), spine = sk.find("Spine"), chest = sk.find("Chest"), neck = sk.find("Neck"), head = sk.find("Head");
  std::vector<Quat> world(static_cast<std::size_t>(nj), quat_identity());

  for (int f = 0; f < nf; ++f) {
    const double t = f / fps;
    const double w = 2 * kPi * t / T;
    const double heading = path.heading(t);
    Vec3 root = path.position(t);
    double height = g.height;
    if (spec.gait == Gait::Walk) height += g.bob * std::cos(2 * w - 2 * kPi * g.duty * 0.5 * 2);
    if (spec.gait == Gait::Run) height -= g.bob * std::cos(2 * w - 2 * kPi * g.duty * 0.5 * 2);
    if (spec.gait == Gait::Idle) height += 0.4 * std::sin(2 * kPi * t / 3.1);  // breathing
    const double sway = spec.gait == Gait::Idle ? 2.5 * std::sin(w) : 1.2 * std::sin(w - kPi / 2);
    root = root + quat_rotate(yaw(heading), Vec3{sway, 0, 0});
    root.y = height;
    const double pelvis_twist = spec.gait == Gait::Idle ? 0.02 * std::sin(w) : 0.10 * std::sin(w);
    const Quat pelvis = yaw(heading + pelvis_twist) * roll(spec.gait == Gait::Idle ? -0.01 * std::sin(w) : 0.03 * std::sin(w));
    world[hips] = pelvis;
    const Quat torso = yaw(heading) * pitch(g.lean) * roll(-0.02 * std::sin(w));
    world[spine] = yaw(heading + pelvis_twist * 0.5) * pitch(g.lean * 0.5);
    world[chest] = torso * pitch(spec.gait == Gait::Idle ? 0.01 * std::sin(2 * kPi * t / 3.1) : 0.0);
    world[neck] = yaw(heading) * pitch(-g.lean * 0.5);
    world[head] = yaw(heading) * pitch(-g.lean * 0.3);
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1 : -1;
      const std::string p = side == 0 ? "Left" : "Right";
      // Arms swing opposite to the legs: the left arm is back when the left foot strikes.
      const double swing = -s * g.arm_swing * std::cos(w) + (spec.gait == Gait::Run ? 0.15 : 0.0);
      const Quat down = roll(-s * 1.35);
      world[sk.find(p + "Collar")] = torso;
      world[sk.find(p + "Shoulder")] = torso * pitch(-swing) * down;
      const double bend = g.elbow + (spec.gait == Gait::Walk ? 0.15 * std::max(0.0, swing) : 0.0);
      world[sk.find(p + "Elbow")] = torso * pitch(-swing - bend) * down;
      world[sk.find(p + "Wrist")] = torso * pitch(-swing - bend) * down;

      // Legs: two-bone IK from the hip joint to the ankle above the foot's ground point.
      const FootState foot = foot_at(path, g, side, t);
      const Vec3 hip = root + quat_rotate(pelvis, sk.offset(sk.find(p + "Hip")));
      const Quat foot_rot = yaw(foot.yaw) * pitch(0.35 * foot.lift * (spec.gait == Gait::Idle ? 0 : 1));
      const Vec3 ankle = foot.pos + Vec3{0, kAnkleHeight, 0};
      Vec3 to = ankle - hip;
      double d = length(to);
      const Vec3 u = normalize(to, Vec3{0, -1, 0});
      d = std::clamp(d, std::fabs(kThigh - kShin) + 1e-6, kThigh + kShin - 1e-6);
      const Vec3 fwd = quat_rotate(yaw(foot.yaw * 0.5 + heading * 0.5), Vec3{0, 0, 1});
      Vec3 fp = fwd - u * dot(fwd, u);
      fp = normalize(fp, Vec3{0, 0, 1});
      const double ca = std::clamp((kThigh * kThigh + d * d - kShin * kShin) / (2 * kThigh * d), -1.0, 1.0);
      const double a = std::acos(ca);
      const Vec3 knee = hip + (u * std::cos(a) + fp * std::sin(a)) * kThigh;
      const Vec3 ankle_reached = hip + u * d;
      world[sk.find(p + "Hip")] = frame_from_down(knee - hip, fp);
      world[sk.find(p + "Knee")] = frame_from_down(ankle_reached - knee, fp);
      world[sk.find(p + "Ankle")] = foot_rot;
      world[sk.find(p + "Toe")] = foot_rot;
    }
    // Local = parent_world^-1 * world; translations are the skeleton's offsets but for the root.
    for (int j = 0; j < nj; ++j) {
      const int par = sk.parent(j);
      clip.rotation(f, j) = par < 0 ? world[j] : quat_normalize(quat_inv_mul(world[par], world[j]));
      clip.translation(f, j) = par < 0 ? root : sk.offset(j);
    }
  }
  return clip;
}

}  // namespace segue
