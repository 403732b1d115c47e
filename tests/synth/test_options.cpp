// synth/options.h: one JSON mapping for every synthesis option (the CLI's --config, the Python
// module, the viewer), its round trip, the mode the inputs imply, and validate()'s refusals.
#include "segue/synth/options.h"

#include <gtest/gtest.h>

#include "segue/synth/synthesizer.h"

using namespace segue;

namespace {
SynthOptions from(const nlohmann::json& j) {
  SynthOptions o;
  const Status s = synth_options_from_json(j, o, "test");
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return o;
}
std::string problem(const nlohmann::json& j) {
  SynthOptions o;
  if (const Status s = synth_options_from_json(j, o, "cfg.json"); !s) return s.error().to_string();
  const Status v = o.validate();
  return v ? "" : v.error().message;
}
}  // namespace

TEST(SynthOptions, BadValuesAreRefusedNamingTheKey) {
  EXPECT_NE(problem({{"half_lfe", 0.2}}).find("unknown key 'half_lfe'"), std::string::npos);
  EXPECT_NE(problem({{"half_lfe", 0.2}}).find("cfg.json"), std::string::npos);
  EXPECT_NE(problem({{"half_life", "slow"}}).find("wrong type"), std::string::npos);
  EXPECT_NE(problem({{"half_life", 0}}).find("half_life must be from 0.001 to 10"), std::string::npos);
  EXPECT_NE(problem({{"threshold", 1.5}}).find("threshold"), std::string::npos);
  EXPECT_NE(problem({{"beam", 0}, {"path", "circle:2"}}).find("beam"), std::string::npos);
  EXPECT_NE(problem({{"seconds", 0}}).find("seconds"), std::string::npos);
  EXPECT_NE(problem({{"mode", "dance"}}).find("mode: expected one of base, random"), std::string::npos);
  EXPECT_NE(problem({{"blend", "smoothly"}}).find("blend"), std::string::npos);
  EXPECT_NE(problem({{"tag_costs", {{"run", -1}}}}).find("tag_costs['run']"), std::string::npos);
  EXPECT_NE(problem({{"steering", {{"horizonn", 1}}}}).find("steering: no value 'horizonn'"), std::string::npos);
  EXPECT_NE(problem({{"matching", {{"search_interval", -1}}}}).find("matching.search_interval"), std::string::npos);
  EXPECT_NE(problem({{"frame", 5}}).find("frame needs clip"), std::string::npos);
  // Inputs belong to their modes.
  EXPECT_NE(problem({{"mode", "plan"}}).find("mode plan needs a plan"), std::string::npos);
  EXPECT_NE(problem({{"mode", "random"}, {"path", "circle:2"}}).find("a path is for mode path or match"), std::string::npos);
  EXPECT_NE(problem({{"mode", "match"}}).find("mode match needs"), std::string::npos);
  EXPECT_NE(problem({{"mode", "base"}, {"clip", "walk"}, {"tags", {"run"}}}).find("tags and tag_costs"), std::string::npos);
  // Inputs are read by the same readers as the files, with their checks.
  EXPECT_NE(problem({{"path", {{0, 0}}}}).find("at least two"), std::string::npos);
  EXPECT_NE(problem({{"steer", {{0, 0, 99}}}}).find("SPEED must be from 0 to 20"), std::string::npos);
  EXPECT_NE(problem({{"plan", {{{"from_clip", "walk"}}}}}).find("plan"), std::string::npos);
  EXPECT_NE(problem(nlohmann::json::array()).find("expected a JSON object"), std::string::npos);
}

TEST(SynthOptions, DefaultsAreValidAndEveryKeyRoundTrips) {
  const SynthOptions defaults;
  EXPECT_TRUE(defaults.validate().ok());
  const nlohmann::json dj = synth_options_to_json(defaults);
  EXPECT_EQ(dj.at("half_life"), defaults.half_life);
  EXPECT_EQ(dj.at("matching").at("search_interval"), defaults.matching.search_interval);
  SynthOptions o = from({{"mode", "match"},
                         {"steer", {{0, 90, 1.3}, {2, -45, 3.0}}},
                         {"seconds", 7.5},
                         {"seed", 42},
                         {"clip", "walk"},
                         {"frame", 3},
                         {"blend", "frames:6"},
                         {"half_life", 0.2},
                         {"fix_feet", true},
                         {"unlock_radius", 0.3},
                         {"threshold", 0.1},
                         {"tags", {"walk"}},
                         {"tag_costs", {{"run", 2.0}}},
                         {"search_interval", 0.2},
                         {"steering", {{"horizon", 1.5}}},
                         {"matching", {{"continue_bias", 0.05}}}});
  ASSERT_TRUE(o.validate().ok());
  EXPECT_EQ(o.mode, SynthMode::Match);
  EXPECT_EQ(o.join, JoinMethod::InBetween);
  EXPECT_EQ(o.in_between, 6);
  EXPECT_NEAR(o.steer[0].yaw, kPi / 2, 1e-12);  // degrees in, radians inside
  EXPECT_EQ(o.matching.search_interval, 0.2);
  EXPECT_EQ(o.matching.continue_bias, 0.05);
  EXPECT_EQ(o.steering.horizon, 1.5);
  EXPECT_EQ(o.limits.costs.at("run"), 2.0);
  const nlohmann::json j = synth_options_to_json(o);
  EXPECT_EQ(j.at("blend"), "frames:6");
  EXPECT_NEAR(j.at("steer")[1][1].get<double>(), -45, 1e-9);
  // What to_json writes, from_json reads back to the same options.
  EXPECT_EQ(synth_options_to_json(from(j)), j);
  // A plan, a path by points and by spline.
  const SynthOptions plan = from({{"plan", {{{"from_clip", "walk"}, {"from_frame", 30}, {"to_clip", "run"}, {"to_frame", 12}}}}});
  ASSERT_EQ(plan.plan.size(), 1u);
  EXPECT_EQ(synth_options_to_json(from(synth_options_to_json(plan))), synth_options_to_json(plan));
  EXPECT_EQ(from({{"path", {{"catmull_rom", {{0, 0}, {2, 5}, {0, 10}}}}}}).path.size() > 3, true);
  // null leaves a key as it was (Python's None).
  EXPECT_EQ(from({{"seconds", nullptr}, {"mode", nullptr}}).seconds, defaults.seconds);
}

TEST(SynthOptions, TheInputsImplyTheModeAndAPathItsLength) {
  EXPECT_EQ(from(nlohmann::json::object()).mode, SynthMode::Random);
  EXPECT_EQ(from({{"plan", {{{"from_clip", "a"}, {"from_frame", 1}, {"to_clip", "b"}, {"to_frame", 2}}}}}).mode, SynthMode::Plan);
  EXPECT_EQ(from({{"steer", "0 0 1.3\n"}}).mode, SynthMode::Steer);
  const SynthOptions path = from({{"path", "square:4"}});
  EXPECT_EQ(path.mode, SynthMode::Path);
  EXPECT_EQ(path.seconds, 0);  // as long as the path needs
  EXPECT_TRUE(path.validate().ok());
  EXPECT_EQ(from({{"path", "square:4"}, {"seconds", 5}}).seconds, 5);
  const SynthOptions along = from({{"mode", "match"}, {"path", "s:8"}});
  EXPECT_EQ(along.mode, SynthMode::Match);
  EXPECT_EQ(along.seconds, 0);
  // An explicit mode wins over what the inputs imply; the check then refuses the mismatch.
  SynthOptions o = from({{"mode", "random"}, {"steer", "0 0 1.3\n"}});
  EXPECT_EQ(o.mode, SynthMode::Random);
  EXPECT_FALSE(o.validate().ok());
}

TEST(SynthOptions, ConfigTextErrorsGiveLineAndColumn) {
  SynthOptions o;
  const Status s = synth_options_from_text("{\n  \"seconds\": 5,\n  oops\n}", o, "cfg.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, "cfg.json");
  EXPECT_EQ(s.error().line, 3);
  EXPECT_GT(s.error().column, 0);
}
