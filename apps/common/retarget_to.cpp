#include "retarget_to.h"

#include <cmath>
#include <filesystem>

#include "segue/clip/contacts.h"
#include "segue/clip/fk.h"
#include "segue/clip/skin.h"
#include "segue/clip/units.h"
#include "segue/retarget/joint_map.h"

namespace segue::cli {

Result<CharacterFile> load_character(const std::string& path, const LoadOptions& load) {
  if (is_scene_file(path)) {
    auto sc = read_scene(path);
    if (!sc) return sc.error();
    return CharacterFile{std::move(sc->skeleton), std::move(sc->clip), std::move(sc->meshes)};
  }
  auto m = load_motion(path, load);
  if (!m) return m.error();
  return CharacterFile{std::move(m->motion.skeleton), std::move(m->motion.clip), {}};
}

std::string character_notice(const CharacterFile& c, const std::string& path) {
  if (!is_scene_file(path) || !c.meshes.empty()) return {};
  return path + " holds a skeleton without a skinned mesh (" + std::to_string(c.skeleton.num_joints()) +
      " joints): motions are retargeted onto it and drawn as the mannequin";
}

bool names_a_file(const std::string& to) {
  const std::string ext = std::filesystem::path(to).extension().string();
  return ext == ".bvh" || ext == ".asf" || ext == ".amc" || is_scene_file(to);
}

namespace {
// The source mapped onto `def` (the mapping's warnings kept), for both retarget_onto forms.
Result<JointMap> map_source(const Skeleton& source, const Clip& clip, const std::string& source_name, const SkeletonDefinition& def,
                            const MapOverrides& overrides, std::vector<std::string>& warnings) {
  auto sm = map_joints(source, &clip, def, overrides);
  if (!sm) return Error(source_name + ": " + sm.error().to_string());
  warnings.insert(warnings.end(), sm->warnings.begin(), sm->warnings.end());
  return sm;
}

Result<Retargeted> onto_motion(const Skeleton& source, const Clip& clip, const JointMap& sm, const SkeletonDefinition& def, const Motion& target,
                               const std::string& target_name, RetargetOptions o) {
  auto tm = map_joints(target.skeleton, &target.clip, def);
  if (!tm) return Error(target_name + ": " + tm.error().to_string());
  const RetargetPlan plan = plan_between(def, sm, target.skeleton, *tm);
  // The target's own frames say what its rest frames mean (its neutral pose).
  if (o.target_neutral.empty()) o.target_neutral = target_neutral_pose(target.skeleton, target.clip, plan);
  return retarget(source, clip, target.skeleton, plan, o);
}
}  // namespace

Result<Retargeted> retarget_onto(const Skeleton& source, const Clip& clip, const std::string& source_name, const std::string& to, const MapOverrides& overrides,
                                 const LoadOptions& load, const RetargetOptions& options, std::vector<std::string>& warnings) {
  const bool to_file = names_a_file(to);
  auto def = find_definition(to_file ? std::string("humanoid") : to);
  if (!def) return def.error();
  auto sm = map_source(source, clip, source_name, *def, overrides, warnings);
  if (!sm) return sm.error();
  if (to_file) {
    auto tl = load_motion(to, load);
    if (!tl) return tl.error();
    return onto_motion(source, clip, *sm, *def, tl->motion, to, options);
  }
  return retarget(source, clip, def->skeleton(), plan_onto_definition(*def, *sm), options);
}

Result<Retargeted> retarget_onto(const Skeleton& source, const Clip& clip, const std::string& source_name, const Motion& target, const std::string& target_name,
                                 const RetargetOptions& options, std::vector<std::string>& warnings) {
  auto def = find_definition("humanoid");
  if (!def) return def.error();
  auto sm = map_source(source, clip, source_name, *def, {}, warnings);
  if (!sm) return sm.error();
  return onto_motion(source, clip, *sm, *def, target, target_name, options);
}

Result<Retargeted> retarget_onto_character(const Skeleton& source, const Clip& clip, const std::string& source_name, const std::string& character_path,
                                           const CharacterFile& character, const RetargetOptions& options, std::vector<std::string>& warnings) {
  auto r = retarget_onto(source, clip, source_name, character_path, {}, {}, options, warnings);
  if (!r || character.meshes.empty()) return r;
  auto def = find_definition("humanoid");
  if (!def) return r;
  const BodyJoints feet = find_body_joints(r->skeleton, &r->clip, *def);
  if (!feet.has_feet()) return r;
  const std::vector<std::uint8_t> contacts = foot_contacts(r->skeleton, r->clip, feet.left_foot, feet.right_foot);
  const double sole = planted_sole_height(r->skeleton, r->clip, character.meshes, rest_positions(r->skeleton), contacts);
  if (sole != 0 && std::abs(sole) < 0.1 * standing_height(r->skeleton, r->clip))
    for (int f = 0; f < r->clip.num_frames(); ++f) r->clip.translation(f, 0).y -= sole;
  return r;
}

Result<FrameRetargeter> FrameRetargeter::make(const Skeleton& source, const Clip& sample, const std::string& character_path, const CharacterFile& character) {
  auto def = find_definition("humanoid");
  if (!def) return def.error();
  auto sm = map_joints(source, &sample, *def);
  if (!sm) return sm.error();
  auto tm = map_joints(character.skeleton, &character.clip, *def);
  if (!tm) return Error(character_path + ": " + tm.error().to_string());
  FrameRetargeter r;
  r.source_ = source;
  r.target_ = character.skeleton;
  r.plan_ = plan_between(*def, *sm, r.target_, *tm);
  r.options_.keep_feet = false;
  r.options_.measure = false;
  r.options_.target_neutral = target_neutral_pose(r.target_, character.clip, r.plan_);
  int hips = -1;
  for (std::size_t t = 0; t < r.plan_.source_of.size() && hips < 0; ++t) hips = r.plan_.source_of[t];
  r.options_.source_neutral =
      hips >= 0 ? neutral_pose(source, sample, hips) : std::vector<Quat>(static_cast<std::size_t>(source.num_joints()), quat_identity());
  // The soles' offset from the sample, as retarget_onto_character finds it for a whole clip.
  auto on = retarget(source, sample, r.target_, r.plan_, r.options_);
  if (!on) return on.error();
  if (!character.meshes.empty()) {
    const BodyJoints feet = find_body_joints(on->skeleton, &on->clip, *def);
    if (feet.has_feet()) {
      const auto contacts = foot_contacts(on->skeleton, on->clip, feet.left_foot, feet.right_foot);
      const double sole = planted_sole_height(on->skeleton, on->clip, character.meshes, rest_positions(on->skeleton), contacts);
      if (std::abs(sole) < 0.1 * standing_height(on->skeleton, on->clip)) r.sole_ = sole;
    }
  }
  return r;
}

Result<Clip> FrameRetargeter::operator()(const Clip& frames) const {
  auto on = retarget(source_, frames, target_, plan_, options_);
  if (!on) return on.error();
  for (int f = 0; f < on->clip.num_frames(); ++f) on->clip.translation(f, 0).y -= sole_;
  return std::move(on->clip);
}

}  // namespace segue::cli
