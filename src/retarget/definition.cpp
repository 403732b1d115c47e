#include "segue/retarget/definition.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "segue/base/file.h"

namespace segue {

int SkeletonDefinition::find(std::string_view n) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

Skeleton SkeletonDefinition::skeleton() const {
  SkeletonBuilder b;
  for (const auto& j : joints)
    b.add_joint(j.name, j.parent, j.offset, j.parent < 0 ? layout_position_rotation(EulerOrder::ZXY) : layout_rotation(EulerOrder::ZXY));
  // An end site goes right after its joint's subtree (joints are declared depth first).
  std::vector<std::pair<int, std::pair<int, Vec3>>> sites;
  for (const auto& [p, o] : end_sites) {
    int last = p;
    for (int k = p + 1; k < static_cast<int>(joints.size()); ++k) {
      int a = joints[k].parent;
      while (a >= 0 && a != p) a = joints[a].parent;
      if (a != p) break;
      last = k;
    }
    sites.push_back({last + 1, {p, o}});
  }
  std::stable_sort(sites.begin(), sites.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [slot, po] : sites) b.add_end_site(po.first, po.second, slot);
  return std::move(b.build()).value();  // validated when the definition was parsed
}

namespace {
Error bad(std::string_view file, const std::string& m) { return Error("skeleton definition: " + m, std::string(file)); }

Result<Vec3> vec3(const nlohmann::json& v, std::string_view file, const std::string& what) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    return bad(file, what + ": expected an array of 3 numbers");
  return Vec3{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}
}  // namespace

namespace {
Result<SkeletonDefinition> interpret(const nlohmann::json& j, std::string_view file);
}  // namespace

Result<SkeletonDefinition> parse_definition(std::string_view text, std::string_view file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return error_at_offset("invalid JSON: " + std::string(e.what()), std::string(file), text, e.byte > 0 ? e.byte - 1 : 0);
  } catch (const nlohmann::json::exception& e) {
    // Not a syntax error but still the text's fault, e.g. a number beyond double's range (1e999).
    return Error("invalid JSON: " + std::string(e.what()), std::string(file));
  }
  try {
    return interpret(j, file);
  } catch (const nlohmann::json::exception& e) {
    // A value of the wrong type somewhere ("name": [] ...): nlohmann names the expected type.
    return bad(file, std::string("unexpected value: ") + e.what());
  }
}

namespace {
// Long: the definition file's keys in the order docs/skeleton_definitions.md gives them, each
// checked where it is read (a table of small checks, not stages).
Result<SkeletonDefinition> interpret(const nlohmann::json& j, std::string_view file) {
  if (!j.is_object()) return bad(file, "expected a JSON object");
  SkeletonDefinition d;
  d.name = j.value("name", std::string());
  d.kind = j.value("kind", std::string());
  d.description = j.value("description", std::string());
  d.length_unit = j.value("length_unit", std::string());
  if (d.name.empty()) return bad(file, "missing \"name\"");
  if (!j.contains("joints") || !j["joints"].is_array() || j["joints"].empty()) return bad(file, "\"joints\" must be a non-empty array");
  std::vector<std::string> aims;
  for (const auto& jj : j["joints"]) {
    if (!jj.is_object() || !jj.contains("name") || !jj["name"].is_string()) return bad(file, "every joint needs a \"name\"");
    JointDefinition jd;
    jd.name = jj["name"].get<std::string>();
    const std::string who = "joint '" + jd.name + "'";
    if (d.find(jd.name) >= 0) return bad(file, who + " is defined twice");
    if (jj.contains("parent") && !jj["parent"].is_null()) {
      if (!jj["parent"].is_string()) return bad(file, who + ": \"parent\" must be a joint name or null");
      jd.parent = d.find(jj["parent"].get<std::string>());
      if (jd.parent < 0) return bad(file, who + ": parent '" + jj["parent"].get<std::string>() + "' must be defined before it");
    } else if (!d.joints.empty()) {
      return bad(file, who + ": only the first joint may have no parent");
    }
    auto off = vec3(jj.value("offset", nlohmann::json::array({0, 0, 0})), file, who + " offset");
    if (!off) return off.error();
    jd.offset = *off;
    const std::string side = jj.value("side", std::string("center"));
    if (side == "left")
      jd.side = Side::Left;
    else if (side == "right")
      jd.side = Side::Right;
    else if (side != "center")
      return bad(file, who + ": \"side\" must be left, right or center");
    jd.weight = jj.value("weight", 1.0);
    jd.required = jj.value("required", false);
    for (const auto& s : jj.value("synonyms", nlohmann::json::array())) {
      if (!s.is_string()) return bad(file, who + ": synonyms must be strings");
      jd.synonyms.push_back(normalize_joint_name(s.get<std::string>()).full);
    }
    // The joint's own name counts first unless the synonyms rank it explicitly ("wrist" before "hand").
    const std::string own = normalize_joint_name(jd.name).base;
    if (std::find(jd.synonyms.begin(), jd.synonyms.end(), own) == jd.synonyms.end()) jd.synonyms.insert(jd.synonyms.begin(), own);
    aims.push_back(jj.value("aim", std::string()));
    d.joints.push_back(std::move(jd));
  }
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    if (aims[i].empty()) continue;
    const int a = d.find(aims[i]);
    if (a < 0) return bad(file, "joint '" + d.joints[i].name + "': aim '" + aims[i] + "' is not a joint");
    int p = d.joints[a].parent;
    while (p >= 0 && p != static_cast<int>(i)) p = d.joints[p].parent;
    if (p != static_cast<int>(i)) return bad(file, "joint '" + d.joints[i].name + "': aim '" + aims[i] + "' is not below it");
    d.joints[i].aim = a;
  }
  for (const auto& e : j.value("end_sites", nlohmann::json::array())) {
    const int p = d.find(e.value("parent", std::string()));
    if (p < 0) return bad(file, "an end site names no defined parent joint");
    auto off = vec3(e.value("offset", nlohmann::json::array({0, 0, 0})), file, "end site offset");
    if (!off) return off.error();
    d.end_sites.push_back({p, *off});
  }
  for (const auto& c : j.value("chains", nlohmann::json::array())) {
    ChainDefinition cd;
    cd.from = d.find(c.value("from", std::string()));
    cd.to = d.find(c.value("to", std::string()));
    if (cd.from < 0 || cd.to < 0) return bad(file, "a chain's \"from\" and \"to\" must be joints");
    for (const auto& n : c.value("joints", nlohmann::json::array())) {
      const int k = n.is_string() ? d.find(n.get<std::string>()) : -1;
      if (k < 0) return bad(file, "a chain names an unknown joint");
      cd.joints.push_back(k);
    }
    if (c.contains("required") && !c["required"].is_boolean()) return bad(file, "a chain's \"required\" must be true or false");
    cd.required = c.value("required", false);
    d.chains.push_back(std::move(cd));
  }
  for (const auto& n : j.value("leg", nlohmann::json::array())) {
    const int k = n.is_string() ? d.find(n.get<std::string>()) : -1;
    if (k < 0) return bad(file, "\"leg\" names an unknown joint");
    d.leg.push_back(k);
  }
  for (const char* key : {"root_anchor", "contacts"}) {
    for (const auto& n : j.value(key, nlohmann::json::array())) {
      const int k = n.is_string() ? d.find(n.get<std::string>()) : -1;
      if (k < 0) return bad(file, std::string("\"") + key + "\" names an unknown joint");
      (std::string(key) == "contacts" ? d.contacts : d.root_anchor).push_back(k);
    }
  }
  if (j.contains("orientation")) {
    for (const char* key : {"up", "forward"}) {
      for (const auto& seg : j["orientation"].value(key, nlohmann::json::array())) {
        const int a = seg.is_array() && seg.size() == 2 && seg[0].is_string() ? d.find(seg[0].get<std::string>()) : -1;
        const int b = seg.is_array() && seg.size() == 2 && seg[1].is_string() ? d.find(seg[1].get<std::string>()) : -1;
        if (a < 0 || b < 0) return bad(file, std::string("\"orientation\".") + key + ": expected [from, to] pairs of joint names");
        (std::string(key) == "up" ? d.up : d.forward).push_back({a, b});
      }
    }
  }
  return d;
}
}  // namespace

Result<SkeletonDefinition> load_definition(const std::string& path) {
  auto f = MappedFile::open(path);
  if (!f) return f.error();
  return parse_definition(f->text(), path);
}

std::string definitions_dir() {
  // $SEGUE_DATA_DIR, else the source tree this was built from (a build tree), else the installed
  // share/segue (cmake --install).
  if (const char* env = std::getenv("SEGUE_DATA_DIR"); env && *env) return std::string(env) + "/skeletons";
  std::error_code ec;
  const std::string source = std::string(SEGUE_SOURCE_DATA_DIR) + "/skeletons";
  if (std::filesystem::is_directory(source, ec)) return source;
  return std::string(SEGUE_INSTALL_DATA_DIR) + "/skeletons";
}

Result<SkeletonDefinition> find_definition(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (name_or_path.find('/') != std::string::npos || fs::path(name_or_path).extension() == ".json") return load_definition(name_or_path);
  const std::string path = definitions_dir() + "/" + name_or_path + ".json";
  if (!fs::is_regular_file(path, ec)) return Error("no skeleton definition named '" + name_or_path + "' (looked for " + path + ")");
  return load_definition(path);
}

}  // namespace segue
