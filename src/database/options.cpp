#include "segue/database/options.h"

#include <algorithm>
#include <cmath>

#include "segue/retarget/definition.h"

namespace segue {
namespace {

constexpr const char* kKeys =
    "threshold, sigma, sigma_rule, sigma_quantile, variation_factor, keep, keep_per_frame, max_per_frame, connect_factor, window, transitions_at, contact_gap, "
    "trivial_frames, prune, nu, height_weight, length_unit, joint_weights, weights, retarget, definition, mirror, clusters, match";

struct Rule {
  const char* name;
  bool TransitionOptions::*flag;
};
constexpr Rule kRules[] = {{"contacts", &TransitionOptions::prune_contacts},   {"local_maxima", &TransitionOptions::prune_local_maxima},
                           {"threshold", &TransitionOptions::prune_threshold}, {"connect", &TransitionOptions::connect_clips},
                           {"trivial", &TransitionOptions::prune_trivial},     {"dead_ends", &TransitionOptions::prune_dead_ends}};

const char* sigma_rule_name(SigmaRule r) { return r == SigmaRule::ClipPairs ? "clip_pairs" : r == SigmaRule::Quantile ? "quantile" : "variation"; }

Error range_error(const char* key, const std::string& what) { return Error(std::string(key) + " must be " + what); }

}  // namespace

const char* transition_frames_name(TransitionFrames f) { return f == TransitionFrames::ContactChanges ? "contact_changes" : "every_frame"; }

Result<TransitionFrames> transition_frames_from_name(std::string_view name) {
  if (name == "every_frame") return TransitionFrames::EveryFrame;
  if (name == "contact_changes") return TransitionFrames::ContactChanges;
  return Error("expected every_frame or contact_changes, found '" + std::string(name) + "'");
}

Status DatabaseOptions::validate() const {
  const TransitionOptions& t = transitions;
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(t.min_probability > 0 && t.min_probability <= 1)) return range_error("threshold", "in (0, 1]");
  if (t.sigma && !(*t.sigma > 0 && finite(*t.sigma))) return range_error("sigma", "a positive number (or unset: from the data)");
  if (!(t.sigma_quantile > 0 && t.sigma_quantile < 1)) return range_error("sigma_quantile", "in (0, 1)");
  if (!(t.variation_factor >= 0 && finite(t.variation_factor))) return range_error("variation_factor", "positive (or 0: the default)");
  if (!(t.keep_probability > 0 && t.keep_probability <= 1)) return range_error("keep", "in (0, 1]");
  // Bounded: the scan keeps this many candidates per frame in memory (1e8 made a 44-frame build
  // take 100 s; 1e9 stored in a database made add fail). No frame has more useful ones.
  if (t.keep_per_frame < 0 || t.keep_per_frame > 10000) return range_error("keep_per_frame", "0 (all) to 10000");
  if (t.max_per_frame < 0 || t.max_per_frame > 10000) return range_error("max_per_frame", "0 (all) to 10000");
  if (t.trivial_frames > 10000) return range_error("trivial_frames", "0 to 10000");
  if (!(t.connect_factor > 0 && finite(t.connect_factor))) return range_error("connect_factor", "positive");
  if (t.window < 1 || t.window > 60) return range_error("window", "1..60 frames");
  if (t.frames == TransitionFrames::ContactChanges && t.window != 1)
    return range_error("window", "1 with transitions at contact changes (they compare single frames)");
  if (!(t.contact_gap > 0 && t.contact_gap <= 10)) return range_error("contact_gap", "in (0, 10] seconds");
  if (t.trivial_frames < 0) return range_error("trivial_frames", "0 or more");
  if (!(weights.nu >= 0 && finite(weights.nu))) return range_error("nu", "0 or more");
  if (!(weights.height >= 0 && finite(weights.height))) return range_error("height_weight", "0 or more");
  if (length_unit && !(*length_unit > 0 && finite(*length_unit))) return range_error("length_unit", "positive (or unset: from the body's height)");
  for (const double w : weights.joint)
    if (!(w >= 0 && finite(w))) return range_error("joint_weights", "0 or more each");
  if (clusters < 0 || clusters > 4096) return range_error("clusters", "0 (from the frame count) to 4096");
  if (retarget && definition.empty()) return range_error("definition", "a definition name or .json file when retargeting");
  return Ok{};
}

nlohmann::json options_to_json(const DatabaseOptions& o) {
  const TransitionOptions& t = o.transitions;
  nlohmann::json prune = nlohmann::json::object();
  for (const Rule& r : kRules) prune[r.name] = t.*(r.flag);
  return {{"threshold", t.min_probability},
          {"sigma", t.sigma ? nlohmann::json(*t.sigma) : nlohmann::json(nullptr)},
          {"sigma_rule", sigma_rule_name(t.sigma_rule)},
          {"sigma_quantile", t.sigma_quantile},
          {"variation_factor", t.variation_factor > 0 ? t.variation_factor : kVariationFactor},
          {"keep", t.keep_probability},
          {"keep_per_frame", t.keep_per_frame},
          {"max_per_frame", t.max_per_frame},
          {"connect_factor", t.connect_factor},
          {"window", t.window},
          {"transitions_at", transition_frames_name(t.frames)},
          {"contact_gap", t.contact_gap},
          {"trivial_frames", t.trivial_frames},
          {"prune", prune},
          {"nu", o.weights.nu},
          {"height_weight", o.weights.height},
          {"length_unit", o.length_unit ? nlohmann::json(*o.length_unit) : nlohmann::json(nullptr)},
          {"joint_weights", o.weights.joint},
          {"retarget", o.retarget},
          {"mirror", o.mirror},
          {"clusters", o.clusters},
          {"match", schema_to_json(o.match)},
          {"definition", o.definition}};
}

// Long: one branch per key of the table in database/options.h, each a line or two.
Status options_from_json(const nlohmann::json& j, DatabaseOptions& o, const std::string& source) {
  if (!j.is_object()) return Error("build options: expected a JSON object of " + std::string(kKeys), source);
  TransitionOptions& t = o.transitions;
  const nlohmann::json* named = nullptr;
  bool rule_given = false;
  try {
    for (const auto& [k, v] : j.items()) {
      if (k == "threshold")
        t.min_probability = v.get<double>();
      else if (k == "sigma") {
        if (v.is_null())
          t.sigma.reset();
        else
          t.sigma = v.get<double>();
      } else if (k == "sigma_rule") {
        const auto r = v.get<std::string>();
        if (r != "variation" && r != "clip_pairs" && r != "quantile")
          return Error("build options: sigma_rule: expected \"variation\", \"clip_pairs\" or \"quantile\", found \"" + r + "\"", source);
        t.sigma_rule = r == "quantile" ? SigmaRule::Quantile : r == "clip_pairs" ? SigmaRule::ClipPairs : SigmaRule::Variation;
        rule_given = true;
      } else if (k == "sigma_quantile")
        t.sigma_quantile = v.get<double>();
      else if (k == "variation_factor")
        t.variation_factor = v.get<double>();
      else if (k == "keep")
        t.keep_probability = v.get<double>();
      else if (k == "keep_per_frame")
        t.keep_per_frame = v.get<int>();
      else if (k == "max_per_frame")
        t.max_per_frame = v.get<int>();
      else if (k == "connect_factor")
        t.connect_factor = v.get<double>();
      else if (k == "window")
        t.window = v.get<int>();
      else if (k == "transitions_at") {
        auto m = transition_frames_from_name(v.get<std::string>());
        if (!m) return Error("build options: transitions_at: " + m.error().message, source);
        t.frames = *m;
      } else if (k == "contact_gap")
        t.contact_gap = v.get<double>();
      else if (k == "trivial_frames")
        t.trivial_frames = v.get<int>();
      else if (k == "prune") {
        if (!v.is_object()) return Error("build options: prune: expected {rule: true|false}", source);
        for (const auto& [key, on] : v.items()) {
          const std::string r = key;  // a structured binding cannot be captured before C++20 in clang 14
          const auto* rule = std::find_if(std::begin(kRules), std::end(kRules), [&](const Rule& x) { return r == x.name; });
          if (rule == std::end(kRules))
            return Error("build options: unknown pruning rule '" + r + "' (contacts, local_maxima, threshold, connect, trivial, dead_ends)", source);
          t.*(rule->flag) = on.get<bool>();
        }
      } else if (k == "nu")
        o.weights.nu = v.get<double>();
      else if (k == "height_weight")
        o.weights.height = v.get<double>();
      else if (k == "length_unit") {
        if (v.is_null())
          o.length_unit.reset();
        else
          o.length_unit = v.get<double>();
      } else if (k == "joint_weights")
        o.weights.joint = v.get<std::vector<double>>();
      else if (k == "weights")
        named = &v;
      else if (k == "retarget")
        o.retarget = v.get<bool>();
      else if (k == "mirror")
        o.mirror = v.get<bool>();
      else if (k == "clusters")
        o.clusters = v.get<int>();
      else if (k == "match") {
        auto s = schema_from_json(v, source);
        if (!s) return s.error();
        o.match = std::move(s).value();
      } else if (k == "definition")
        o.definition = v.get<std::string>();
      else
        return Error("build options: unknown key '" + k + "' (" + kKeys + ")", source);
    }
    if (j.contains("sigma_quantile") && !rule_given) t.sigma_rule = SigmaRule::Quantile;
    if (named) {
      // By the definition's joint names, over its own weights.
      if (!o.retarget) return Error("build options: joint weights by name need a definition (retarget on)", source);
      auto def = find_definition(o.definition);
      if (!def) return def.error();
      o.weights.joint.clear();
      for (const auto& d : def->joints) o.weights.joint.push_back(d.weight);
      for (const auto& [name, w] : named->items()) {
        const std::string joint = name;  // clang 14 cannot capture structured bindings
        const auto it = std::find_if(def->joints.begin(), def->joints.end(), [&](const auto& d) { return d.name == joint; });
        if (it == def->joints.end()) return Error("build options: weights: no joint '" + joint + "' in definition '" + def->name + "'", source);
        const double x = w.get<double>();
        if (!(x >= 0)) return Error("build options: weights: '" + joint + "' is negative", source);
        o.weights.joint[it - def->joints.begin()] = x;
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return Error(std::string("build options: ") + e.what(), source);
  }
  return Ok{};
}

Status options_from_text(std::string_view text, DatabaseOptions& options, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return error_at_offset("not JSON (expected an object of build options, docs/cli.md)", file, text, e.byte > 0 ? e.byte - 1 : 0);
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range: a number beyond a double
    return Error(std::string("not usable JSON: ") + e.what(), file);
  }
  return options_from_json(j, options, file);
}

}  // namespace segue
