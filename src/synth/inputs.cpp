#include "segue/synth/inputs.h"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "segue/math/vec3.h"
#include "segue/synth/spline.h"

namespace segue {
namespace {
Result<nlohmann::json> parse_json(std::string_view text, const std::string& file, const char* expected) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return error_at_offset(std::string("not JSON (expected ") + expected + ")", file, text, e.byte > 0 ? e.byte - 1 : 0);
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range: a number beyond a double
    return Error(std::string("not usable JSON (") + e.what() + "; expected " + expected + ")", file);
  }
}

// The array under `key` of a JSON object, at most kMaxInputItems long (`shape` and `items` for
// the messages).
Result<nlohmann::json> array_under(std::string_view text, const std::string& file, const char* key, const char* shape, const char* items) {
  auto j = parse_json(text, file, shape);
  if (!j) return j.error();
  if (!j->is_object() || !j->contains(key) || !(*j)[key].is_array()) return Error(std::string("expected ") + shape, file);
  if ((*j)[key].size() > kMaxInputItems) return Error("more than " + std::to_string(kMaxInputItems) + " " + items, file);
  return std::move((*j)[key]);
}

// A whole number in [0, 2^31) (plan frames): 1e20 or 2.5 are refused, not wrapped.
bool frame_number(const nlohmann::json& v, int& out) {
  if (!v.is_number()) return false;
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < 0 || d >= 2147483648.0 || std::floor(d) != d) return false;
  out = static_cast<int>(d);
  return true;
}
}  // namespace

Result<std::vector<PlanStep>> parse_plan(std::string_view text, const std::string& file) {
  static constexpr const char* kShape = "{\"transitions\": [{\"from_clip\", \"from_frame\", \"to_clip\", \"to_frame\"}, ...]}";
  auto array = array_under(text, file, "transitions", kShape, "steps");
  if (!array) return array.error();
  const nlohmann::json& steps = *array;
  std::vector<PlanStep> out;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto& s = steps[k];
    const std::string at = "step " + std::to_string(k + 1) + ": ";
    if (!s.is_object()) return Error(at + "expected an object with from_clip, from_frame, to_clip, to_frame", file);
    PlanStep p;
    for (const char* key : {"from_clip", "to_clip"}) {
      if (!s.contains(key) || !s[key].is_string() || s[key].get<std::string>().empty()) return Error(at + key + " must be a clip name", file);
    }
    p.from_clip = s["from_clip"].get<std::string>();
    p.to_clip = s["to_clip"].get<std::string>();
    if (!s.contains("from_frame") || !frame_number(s["from_frame"], p.from_frame)) return Error(at + "from_frame must be a whole number from 0", file);
    if (!s.contains("to_frame") || !frame_number(s["to_frame"], p.to_frame)) return Error(at + "to_frame must be a whole number from 0", file);
    out.push_back(std::move(p));
  }
  if (out.empty()) return Error("the plan has no transitions", file);
  return out;
}

Result<std::vector<std::array<double, 2>>> parse_path(std::string_view text, const std::string& file) {
  static constexpr const char* kShape = "{\"points\": [[x, z], ...]}, {\"catmull_rom\": [[x, z], ...]} or {\"bezier\": [[x, z], ...]} in metres";
  const char* key = "points";
  {
    auto j = parse_json(text, file, kShape);
    if (!j) return j.error();
    if (j->is_object() && j->contains("catmull_rom"))
      key = "catmull_rom";
    else if (j->is_object() && j->contains("bezier"))
      key = "bezier";
  }
  auto array = array_under(text, file, key, kShape, "points");
  if (!array) return array.error();
  const nlohmann::json& pts = *array;
  std::vector<std::array<double, 2>> out;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto& q = pts[k];
    if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number()) return Error("point " + std::to_string(k + 1) + ": expected [x, z]", file);
    const double x = q[0].get<double>(), z = q[1].get<double>();
    if (!std::isfinite(x) || !std::isfinite(z) || std::abs(x) > 1e5 || std::abs(z) > 1e5)
      return Error("point " + std::to_string(k + 1) + ": coordinates must be finite metres within 100 km", file);
    out.push_back({x, z});
  }
  if (std::string_view(key) != "points") {
    auto curve = sample_spline(std::string_view(key) == "bezier" ? SplineKind::Bezier : SplineKind::CatmullRom, out);
    if (!curve) return Error(curve.error().message, file);
    return std::move(curve).value();
  }
  if (out.size() < 2) return Error("a path needs at least two points", file);
  return out;
}

Status parse_join(std::string_view spec, StreamOptions& o) {
  if (spec == "inertialize") {
    o.join = JoinMethod::Inertialize;
    return Ok{};
  }
  if (spec.substr(0, 7) == "frames:") {
    const std::string n(spec.substr(7));
    char* end = nullptr;
    const long v = std::strtol(n.c_str(), &end, 10);
    if (!n.empty() && *end == '\0' && v >= 0 && v <= 120) {
      o.join = JoinMethod::InBetween;
      o.in_between = static_cast<int>(v);
      return Ok{};
    }
  }
  return Error("expected inertialize or frames:N (N in-between frames, 0..120), found '" + std::string(spec) + "'");
}

Result<std::vector<SynthOptions::SteerCommand>> parse_steer_script(std::string_view text, const std::string& file) {
  std::vector<SynthOptions::SteerCommand> out;
  std::size_t start = 0;
  for (int ln = 1; start <= text.size(); ++ln) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string body(text.substr(start, end - start));
    start = end + 1;
    if (const auto hash = body.find('#'); hash != std::string::npos) body.resize(hash);
    double v[3];
    const char* p = body.c_str();
    const auto col = [&] { return static_cast<int>(p - body.c_str()) + 1; };
    int k = 0;
    for (; k < 3; ++k) {
      while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
      if (*p == 0) break;
      char* stop = nullptr;
      v[k] = std::strtod(p, &stop);
      if (stop == p || !std::isfinite(v[k])) return Error("expected a number (TIME DIRECTION_DEG SPEED)", file, ln, col());
      p = stop;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (k == 0 && *p == 0) {
      if (end == text.size()) break;
      continue;
    }
    if (k < 3) return Error("expected TIME DIRECTION_DEG SPEED, got " + std::to_string(k) + " numbers", file, ln, col());
    if (*p != 0) return Error("unexpected text after SPEED", file, ln, col());
    if (v[0] < 0 || v[0] > kMaxSynthSeconds)
      return Error("TIME must be from 0 to " + std::to_string(static_cast<int>(kMaxSynthSeconds)) + " seconds", file, ln, 1);
    if (!out.empty() && v[0] < out.back().time) return Error("times must not decrease", file, ln, 1);
    if (v[2] < 0 || v[2] > 20) return Error("SPEED must be from 0 to 20 m/s", file, ln, 1);
    if (out.size() >= kMaxInputItems) return Error("more than " + std::to_string(kMaxInputItems) + " commands", file, ln, 1);
    out.push_back({v[0], v[1] * kPi / 180, v[2]});
    if (end == text.size()) break;
  }
  if (out.empty()) return Error("no steering commands (lines TIME DIRECTION_DEG SPEED)", file);
  return out;
}

}  // namespace segue
