#include "segue/match/schema.h"

#include <cmath>
#include <sstream>

#include "segue/base/suggest.h"

namespace segue {

namespace {
constexpr const char* kKinds = "position, velocity, trajectory_position, trajectory_direction";
constexpr int kMaxValues = 256;
constexpr double kMaxTime = 10;
}  // namespace

int MatchChannel::values() const { return is_trajectory() ? 2 * static_cast<int>(times.size()) : 3; }

int MatchSchema::values() const {
  int n = 0;
  for (const auto& c : channels) n += c.values();
  return n;
}

bool operator==(const MatchChannel& a, const MatchChannel& b) { return a.kind == b.kind && a.joint == b.joint && a.times == b.times && a.weight == b.weight; }

const char* channel_kind_name(ChannelKind k) {
  switch (k) {
    case ChannelKind::Position:
      return "position";
    case ChannelKind::Velocity:
      return "velocity";
    case ChannelKind::TrajectoryPosition:
      return "trajectory_position";
    case ChannelKind::TrajectoryDirection:
      return "trajectory_direction";
  }
  return "?";
}

std::string channel_label(const MatchChannel& c) {
  std::ostringstream s;
  s << channel_kind_name(c.kind) << ' ';
  if (!c.is_trajectory()) {
    s << c.joint;
  } else {
    s.precision(2);
    for (std::size_t k = 0; k < c.times.size(); ++k) s << (k ? "," : "") << c.times[k];
  }
  return s.str();
}

MatchSchema default_match_schema() {
  const std::vector<double> t = {1.0 / 3, 2.0 / 3, 1.0};
  MatchSchema s;
  s.channels = {{ChannelKind::Position, "LeftFoot", {}, 0.75}, {ChannelKind::Position, "RightFoot", {}, 0.75}, {ChannelKind::Velocity, "LeftFoot", {}, 1.0},
                {ChannelKind::Velocity, "RightFoot", {}, 1.0}, {ChannelKind::Velocity, "Hips", {}, 1.0},       {ChannelKind::TrajectoryPosition, "", t, 2.0},
                {ChannelKind::TrajectoryDirection, "", t, 1.5}};
  return s;
}

nlohmann::json schema_to_json(const MatchSchema& s) {
  nlohmann::json ch = nlohmann::json::array();
  for (const auto& c : s.channels) {
    nlohmann::json j = {{"kind", channel_kind_name(c.kind)}, {"weight", c.weight}};
    if (c.is_trajectory())
      j["times"] = c.times;
    else
      j["joint"] = c.joint;
    ch.push_back(j);
  }
  return {{"channels", ch}};
}

Result<MatchSchema> schema_from_json(const nlohmann::json& j, const std::string& source) {
  const auto bad = [&](const std::string& m) { return Error("match schema: " + m, source); };
  if (!j.is_object() || !j.contains("channels") || !j.at("channels").is_array()) return bad("expected {\"channels\": [{\"kind\": ..., \"weight\": ...}, ...]}");
  for (const auto& [k, v] : j.items())
    if (k != "channels") return bad("unknown key '" + k + "' (channels)");
  MatchSchema s;
  int n = 0;
  for (const auto& c : j.at("channels")) {
    const std::string at = "channel " + std::to_string(++n) + ": ";
    if (!c.is_object()) return bad(at + "expected an object with kind and weight");
    MatchChannel m;
    bool kind = false;
    for (const auto& [k, v] : c.items()) {
      if (k == "kind") {
        if (!v.is_string()) return bad(at + "kind: expected one of " + kKinds);
        const std::string name = v.get<std::string>();
        if (name == "position")
          m.kind = ChannelKind::Position;
        else if (name == "velocity")
          m.kind = ChannelKind::Velocity;
        else if (name == "trajectory_position")
          m.kind = ChannelKind::TrajectoryPosition;
        else if (name == "trajectory_direction")
          m.kind = ChannelKind::TrajectoryDirection;
        else
          return bad(at + "unknown kind '" + name + "' (" + kKinds + ")");
        kind = true;
      } else if (k == "joint") {
        if (!v.is_string() || v.get<std::string>().empty()) return bad(at + "joint: expected a joint name");
        m.joint = v.get<std::string>();
      } else if (k == "times") {
        if (!v.is_array() || v.empty()) return bad(at + "times: expected a list of seconds");
        for (const auto& t : v) {
          if (!t.is_number() || !std::isfinite(t.get<double>()) || std::fabs(t.get<double>()) > kMaxTime || t.get<double>() == 0)
            return bad(at + "times: expected seconds in [-10, 10], not 0");
          m.times.push_back(t.get<double>());
        }
      } else if (k == "weight") {
        if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0) return bad(at + "weight: expected a number >= 0");
        m.weight = v.get<double>();
      } else {
        return bad(at + "unknown key '" + k + "' (kind, joint, times, weight)");
      }
    }
    if (!kind) return bad(at + "no kind (" + kKinds + ")");
    if (m.is_trajectory() && m.times.empty()) return bad(at + std::string(channel_kind_name(m.kind)) + " needs times");
    if (m.is_trajectory() && !m.joint.empty()) return bad(at + "a trajectory channel has no joint (it is the root's)");
    if (!m.is_trajectory() && m.joint.empty()) return bad(at + std::string(channel_kind_name(m.kind)) + " needs a joint");
    if (!m.is_trajectory() && !m.times.empty()) return bad(at + "times belong to trajectory channels");
    s.channels.push_back(std::move(m));
  }
  if (s.channels.empty()) return bad("no channels");
  if (s.values() > kMaxValues) return bad(std::to_string(s.values()) + " values; at most " + std::to_string(kMaxValues));
  return s;
}

Result<MatchSchema> schema_from_text(std::string_view text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return error_at_offset("match schema: not JSON (expected {\"channels\": [...]}, docs/synthesis.md)", file, text, e.byte > 0 ? e.byte - 1 : 0);
  } catch (const nlohmann::json::exception& e) {
    return Error(std::string("match schema: not usable JSON: ") + e.what(), file);
  }
  return schema_from_json(j, file);
}

Result<std::vector<int>> schema_joints(const MatchSchema& s, const Skeleton& sk) {
  std::vector<int> out;
  for (const auto& c : s.channels) {
    if (c.is_trajectory()) {
      out.push_back(-1);
      continue;
    }
    const int j = sk.find(c.joint);
    if (j < 0) {
      std::vector<std::string> names;
      for (int k = 0; k < sk.num_joints(); ++k) names.push_back(sk.name(k));
      std::string m = "match schema: the skeleton has no joint '" + c.joint + "'";
      const auto near = closest_names(c.joint, names);
      if (!near.empty()) {
        m += " (closest:";
        for (const auto& x : near) m += " " + x;
        m += ")";
      }
      return Error(m);
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace segue
