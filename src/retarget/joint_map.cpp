#include "segue/retarget/joint_map.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "segue/clip/fk.h"
#include "segue/base/file.h"

namespace segue {

std::string_view map_method_name(MapMethod m) {
  switch (m) {
    case MapMethod::Override:
      return "override";
    case MapMethod::Name:
      return "name";
    case MapMethod::Synonym:
      return "synonym";
    case MapMethod::Chain:
      return "chain";
    case MapMethod::Unmapped:
      break;
  }
  return "unmapped";
}

int JointMap::num_mapped() const {
  return static_cast<int>(std::count_if(joints.begin(), joints.end(), [](const JointMatch& m) { return m.source >= 0; }));
}

Result<MapOverrides> load_map_overrides(const std::string& path) {
  auto f = MappedFile::open(path);
  if (!f) return f.error();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f->text());
  } catch (const nlohmann::json::exception& e) {  // syntax, or a number beyond double's range
    return Error(std::string("invalid JSON: ") + e.what(), path);
  }
  if (!j.is_object() || !j.contains("map") || !j["map"].is_object()) return Error("expected {\"map\": {\"DefinitionJoint\": \"source joint\" or null}}", path);
  MapOverrides o;
  for (const auto& [k, v] : j["map"].items()) {  // only is_* checks and get<string> after is_string: nothing throws
    if (v.is_null())
      o[k] = std::nullopt;
    else if (v.is_string())
      o[k] = v.get<std::string>();
    else
      return Error("map entry '" + k + "': expected a source joint name or null", path);
  }
  return o;
}

namespace {

bool is_ancestor(const Skeleton& s, int a, int j) {
  for (int p = s.parent(j); p >= 0; p = s.parent(p))
    if (p == a) return true;
  return false;
}

}  // namespace

namespace {

// One map_joints, in its stages: overrides, names (every agreeing pair, best rank first), chains
// (joints between two mapped ones, by position), the required joints, the hierarchy, left/right.
struct JointMapper {
  JointMapper(const Skeleton& source, const Clip* first_pose, const SkeletonDefinition& definition)
      : src(source), pose(first_pose), def(definition), nd(static_cast<int>(definition.joints.size())), ns(source.num_joints()) {
    std::set<std::string> known;
    for (const auto& j : def.joints) known.insert(j.synonyms.begin(), j.synonyms.end());
    auto is_known = [&known](std::string_view b) { return known.count(std::string(b)) > 0; };
    for (int s = 0; s < ns; ++s) nn.push_back(normalize_joint_name(src.name(s), is_known));
    m.joints.assign(nd, {});
    fixed.assign(nd, false);
    taken.assign(ns, false);
    in_chain.assign(nd, false);
    for (const auto& c : def.chains)
      for (int k : c.joints) in_chain[k] = true;
  }

  const Skeleton& src;
  const Clip* pose;
  const SkeletonDefinition& def;
  const int nd, ns;
  std::vector<NormalizedName> nn;
  JointMap m;
  std::vector<bool> fixed, taken, in_chain;
  std::vector<Vec3> sp, dp;  // source (first frame) and definition (rest) joint positions
  Vec3 left_def, left_src;   // the body's left, up x forward, in each

  // 1. Overrides.
  Status apply_overrides(const MapOverrides& overrides) {
    for (const auto& [dname, sname] : overrides) {
      const int d = def.find(dname);
      if (d < 0) return Error("mapping override names '" + dname + "', which is not a joint of '" + def.name + "'");
      fixed[d] = true;
      if (!sname) continue;
      const int s = src.find(*sname);
      if (s < 0) return Error("mapping override for '" + dname + "' names '" + *sname + "', which is not a joint of the source");
      m.joints[d] = {s, MapMethod::Override, 1.0};
      taken[s] = true;
    }
    return Ok{};
  }

  // 2. Names: every (definition joint, source joint) pair whose names agree, best rank first.
  void match_names() {
    struct Cand {
      int rank, d, s;
    };
    std::vector<Cand> cands;
    for (int d = 0; d < nd; ++d) {
      const auto& jd = def.joints[d];
      if (fixed[d] || in_chain[d]) continue;
      for (int s = 0; s < ns; ++s) {
        if (taken[s]) continue;
        const auto& n = nn[s];
        for (std::size_t k = 0; k < jd.synonyms.size(); ++k) {
          const bool full = n.full == jd.synonyms[k];
          const bool base = n.side == jd.side && n.base == jd.synonyms[k];
          if (full || base) {
            // An exact full-name match outranks any side-and-base match.
            cands.push_back({full ? static_cast<int>(k) * 2 : 1000 + static_cast<int>(k) * 2, d, s});
            break;
          }
        }
      }
    }
    std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.rank != b.rank ? a.rank < b.rank : a.s < b.s; });
    for (std::size_t i = 0; i < cands.size(); ++i) {
      const Cand& c = cands[i];
      auto& mj = m.joints[c.d];
      if (mj.source >= 0 || taken[c.s]) continue;
      // Two free sources equally good for one joint: say so (the one nearer the root is taken).
      for (std::size_t k = i + 1; k < cands.size() && cands[k].rank == c.rank; ++k)
        if (cands[k].d == c.d && !taken[cands[k].s])
          m.warnings.push_back("ambiguous: '" + src.name(c.s) + "' and '" + src.name(cands[k].s) + "' both match '" + def.joints[c.d].name + "'; took '" +
                               src.name(c.s) + "'");
      const int k = (c.rank % 1000) / 2;
      mj = {c.s, k == 0 ? MapMethod::Name : MapMethod::Synonym, k == 0 ? 1.0 : std::max(0.5, 0.95 - 0.05 * k)};
      taken[c.s] = true;
    }
  }

  // 3. Chains: the source joints strictly between the mappings of `from` and `to`, by position.
  void fill_chains() {
    for (const auto& c : def.chains) {
      const int sf = m.joints[c.from].source;
      int st = m.joints[c.to].source;
      // No joint for the chain's end (a rig whose spine goes straight to the head): run the chain
      // to the first mapped child of the end instead.
      for (int d = 0; d < nd && st < 0; ++d)
        if (def.joints[d].parent == c.to) st = m.joints[d].source;
      if (sf < 0 || st < 0) continue;
      if (!is_ancestor(src, sf, st)) {
        m.warnings.push_back("chain " + def.joints[c.from].name + " -> " + def.joints[c.to].name + ": '" + src.name(sf) + "' is not above '" + src.name(st) +
                             "'");
        continue;
      }
      std::vector<int> path;
      for (int p = src.parent(st); p != sf; p = src.parent(p)) path.push_back(p);
      std::reverse(path.begin(), path.end());
      std::vector<int> free;
      for (int p : path)
        if (!taken[p]) free.push_back(p);
      const int n = static_cast<int>(free.size()), k = static_cast<int>(c.joints.size());
      auto assign = [&](int joint, int s) {
        if (fixed[joint]) return;
        m.joints[joint] = {s, MapMethod::Chain, 0.8};
        taken[s] = true;
      };
      if (n == 0 || k == 0) continue;
      assign(c.joints.back(), free.back());                          // the last joint (e.g. Chest, where arms branch)
      if (n >= 2 && k >= 2) assign(c.joints.front(), free.front());  // the first (e.g. Spine)
      for (int i = 1; i + 1 < k && i < n - 1; ++i) assign(c.joints[i], free[i]);
    }
  }

  // 4. Required joints.
  Status check_required() const {
    std::string missing;
    for (int d = 0; d < nd; ++d)
      if (def.joints[d].required && m.joints[d].source < 0) missing += (missing.empty() ? "" : ", ") + def.joints[d].name;
    for (const auto& c : def.chains) {
      if (!c.required || std::any_of(c.joints.begin(), c.joints.end(), [&](int k) { return m.joints[k].source >= 0; })) continue;
      std::string names;
      for (int k : c.joints) names += (names.empty() ? "" : " or ") + def.joints[k].name;
      missing += (missing.empty() ? "" : ", ") + names;
    }
    if (!missing.empty())
      return Error("cannot map this skeleton (root '" + src.name(0) + "', " + std::to_string(ns) + " joints) onto '" + def.name + "': nothing matches " +
                   missing + ". Is it a " + (def.kind.empty() ? def.name : def.kind) +
                   "? Its joints can be mapped by hand with a mapping override file (docs/skeleton_definitions.md).");
    return Ok{};
  }

  // 5. Hierarchy: each mapping lies below the mapping of its nearest mapped definition ancestor.
  Status check_hierarchy() const {
    for (int d = 0; d < nd; ++d) {
      const int s = m.joints[d].source;
      if (s < 0) continue;
      int a = def.joints[d].parent;
      while (a >= 0 && m.joints[a].source < 0) a = def.joints[a].parent;
      if (a < 0) continue;
      const int sa = m.joints[a].source;
      if (!is_ancestor(src, sa, s))
        return Error("'" + def.joints[d].name + "' maps to '" + src.name(s) + "', which is not below '" + src.name(sa) + "' (the mapping of '" +
                     def.joints[a].name + "'): fix the names, or map them by hand with a mapping override file");
    }
    return Ok{};
  }

  // 6. Left/right. The definition's "orientation" names joints giving up (e.g. Hips -> Head) and
  //    forward (e.g. feet -> toes, summed over both sides, so side-independent); left = up x forward
  //    in the definition's rest pose and in the source's first frame. Every mapped left/right pair
  //    rooted at a center joint (hips, collars) must point the same way along it; votes are
  //    weighted by the pair's distance in the source.
  bool orient() {
    sp = pose && pose->num_frames() > 0 ? fk_positions(src, *pose, 0) : rest_positions(src);
    dp = rest_positions(def.skeleton());
    const auto direction = [&](const std::vector<std::pair<int, int>>& segs, bool source_side, bool& ok) {
      Vec3 v{};
      ok = false;
      for (auto [a, b] : segs) {
        const int sa = m.joints[a].source, sb = m.joints[b].source;
        if (sa < 0 || sb < 0) continue;
        v += source_side ? sp[sb] - sp[sa] : dp[b] - dp[a];
        ok = true;
      }
      return v;
    };
    bool up_ok = false, fwd_ok = false, up_ok2 = false, fwd_ok2 = false;
    left_def = cross(direction(def.up, false, up_ok), direction(def.forward, false, fwd_ok));
    left_src = cross(direction(def.up, true, up_ok2), direction(def.forward, true, fwd_ok2));
    return up_ok && fwd_ok && up_ok2 && fwd_ok2;
  }

  // The mapped left/right pairs that vote (definition joints left, right).
  std::vector<std::pair<int, int>> side_pairs() const {
    std::vector<std::pair<int, int>> pairs;
    for (int d = 0; d < nd; ++d) {
      const auto& jd = def.joints[d];
      if (jd.side != Side::Left) continue;
      const auto base = normalize_joint_name(jd.name).base;
      // Only the first sided joint of each limb votes (its parent is a center joint): it sits at a
      // fixed place on the body, where hands and feet may cross the midline in a frame.
      if (jd.parent < 0 || def.joints[jd.parent].side != Side::Center) continue;
      for (int e = 0; e < nd; ++e)
        if (def.joints[e].side == Side::Right && normalize_joint_name(def.joints[e].name).base == base)
          if (m.joints[d].source >= 0 && m.joints[e].source >= 0) pairs.push_back({d, e});
    }
    return pairs;
  }

  Status check_sides(const std::vector<std::pair<int, int>>& pairs, bool oriented) {
    if (!pairs.empty()) {
      if (!oriented || length(left_src) < 1e-9 || length(left_def) < 1e-9) {
        m.warnings.push_back("left/right not checked: the joints that tell up and forward (the definition's \"orientation\") are not all mapped");
      } else {
        double agree = 0, disagree = 0;
        std::string swapped;
        for (auto [l, r] : pairs) {
          const Vec3 vs = sp[m.joints[static_cast<std::size_t>(l)].source] - sp[m.joints[static_cast<std::size_t>(r)].source];
          const double expect = dot(dp[l] - dp[r], left_def);
          if (expect == 0) continue;
          if ((dot(vs, left_src) >= 0) == (expect > 0)) {
            agree += length(vs);
          } else {
            disagree += length(vs);
            swapped += (swapped.empty() ? "" : ", ") + def.joints[l].name;
          }
        }
        if (disagree > agree)
          return Error("left/right swap: the joints mapped to " + swapped +
                       " lie on the source's right side; check the names, or map them by hand with a mapping override file");
        if (disagree > 0) m.warnings.push_back("left/right looks swapped for " + swapped + " in the first frame's pose");
      }
    }
    return Ok{};
  }
};

}  // namespace

Result<JointMap> map_joints(const Skeleton& src, const Clip* pose, const SkeletonDefinition& def, const MapOverrides& overrides) {
  JointMapper j(src, pose, def);
  if (auto s = j.apply_overrides(overrides); !s) return s.error();
  j.match_names();
  j.fill_chains();
  if (auto s = j.check_required(); !s) return s.error();
  if (auto s = j.check_hierarchy(); !s) return s.error();
  const bool oriented = j.orient();
  if (auto s = j.check_sides(j.side_pairs(), oriented); !s) return s.error();
  JointMap& m = j.m;
  m.target_of_source.assign(j.ns, -1);
  for (int d = 0; d < j.nd; ++d)
    if (m.joints[d].source >= 0) m.target_of_source[m.joints[d].source] = d;
  return std::move(m);
}

int mapped_joint(const JointMap& map, const SkeletonDefinition& def, std::string_view name) {
  const int d = def.find(name);
  return d >= 0 ? map.joints[d].source : -1;
}

BodyJoints body_joints(const JointMap& map, const SkeletonDefinition& def) {
  return {mapped_joint(map, def, "LeftFoot"), mapped_joint(map, def, "RightFoot"), mapped_joint(map, def, "Hips")};
}

BodyJoints find_body_joints(const Skeleton& skeleton, const Clip* pose, const SkeletonDefinition& def) {
  // The definition's own names (a retargeted clip, or an exporter that uses them): no mapping.
  if (skeleton.find("LeftFoot") >= 0 && skeleton.find("RightFoot") >= 0) return {skeleton.find("LeftFoot"), skeleton.find("RightFoot"), skeleton.find("Hips")};
  auto m = map_joints(skeleton, pose, def);
  return m ? body_joints(*m, def) : BodyJoints{};
}

}  // namespace segue
