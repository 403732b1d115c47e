// database/options.h: one JSON mapping, round trip, unknown keys and bad ranges refused; a
// database written with the older spelling of the stored parameters still reads.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include "segue/database/database.h"
#include "segue/database/options.h"
#include "test_util.h"

using namespace segue;

TEST(Options, DefaultsAreValidAndRoundTrip) {
  DatabaseOptions o;
  ASSERT_TRUE(o.validate().ok());
  o.transitions.min_probability = 0.35;
  o.transitions.sigma = 0.7;
  o.transitions.window = 4;
  o.transitions.prune_contacts = false;
  o.transitions.connect_clips = false;
  o.weights.nu = 0.01;
  o.length_unit = 0.01;
  o.weights.joint = {1, 0.5, 0};
  const nlohmann::json j = options_to_json(o);
  EXPECT_EQ(j.at("threshold"), 0.35);
  EXPECT_EQ(j.at("prune").at("connect"), false);
  DatabaseOptions back;
  ASSERT_TRUE(options_from_json(j, back, "test").ok());
  EXPECT_EQ(options_to_json(back), j);
  EXPECT_EQ(back.transitions.sigma, 0.7);
  // null means "from the data".
  DatabaseOptions unset;
  ASSERT_TRUE(options_from_json({{"sigma", nullptr}, {"length_unit", nullptr}}, unset, "test").ok());
  EXPECT_FALSE(unset.transitions.sigma.has_value());
  EXPECT_FALSE(unset.length_unit.has_value());
}

TEST(Options, UnknownKeysAndRulesAreRefusedNamingTheSource) {
  DatabaseOptions o;
  const Status s = options_from_json({{"treshold", 0.3}}, o, "cfg.json");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, "cfg.json");
  EXPECT_NE(s.error().message.find("unknown key 'treshold'"), std::string::npos);
  EXPECT_FALSE(options_from_json({{"prune", {{"everything", false}}}}, o, "cfg.json").ok());
  EXPECT_FALSE(options_from_json({{"window", "four"}}, o, "cfg.json").ok());
  EXPECT_FALSE(options_from_json(nlohmann::json::array(), o, "cfg.json").ok());
}

TEST(Options, AQuantileAloneSelectsTheQuantileRule) {
  DatabaseOptions o;
  ASSERT_TRUE(options_from_json({{"sigma_quantile", 0.3}}, o, "test").ok());
  EXPECT_EQ(o.transitions.sigma_rule, SigmaRule::Quantile);
  DatabaseOptions p;
  ASSERT_TRUE(options_from_json({{"sigma_quantile", 0.3}, {"sigma_rule", "clip_pairs"}}, p, "test").ok());
  EXPECT_EQ(p.transitions.sigma_rule, SigmaRule::ClipPairs);
}

TEST(Options, ValidateRefusesEachOutOfRangeValue) {
  const auto refused = [](auto change, const char* key) {
    DatabaseOptions o;
    change(o);
    const Status s = o.validate();
    EXPECT_FALSE(s.ok()) << key;
    if (!s.ok()) {
      EXPECT_EQ(s.error().message.rfind(key, 0), 0u) << s.error().message;
    }
  };
  refused([](DatabaseOptions& o) { o.transitions.min_probability = 0; }, "threshold");
  refused([](DatabaseOptions& o) { o.transitions.min_probability = 1.5; }, "threshold");
  refused([](DatabaseOptions& o) { o.transitions.sigma = -1; }, "sigma");
  refused([](DatabaseOptions& o) { o.transitions.sigma = std::nan(""); }, "sigma");
  refused([](DatabaseOptions& o) { o.transitions.keep_probability = -0.1; }, "keep");
  refused([](DatabaseOptions& o) { o.transitions.trivial_frames = -3; }, "trivial_frames");
  refused([](DatabaseOptions& o) { o.transitions.window = 0; }, "window");
  refused([](DatabaseOptions& o) { o.weights.nu = -0.5; }, "nu");
  refused([](DatabaseOptions& o) { o.weights.height = -1; }, "height_weight");
  refused([](DatabaseOptions& o) { o.weights.joint = {1, -2}; }, "joint_weights");
  refused([](DatabaseOptions& o) { o.length_unit = 0.0; }, "length_unit");
  // Unbounded before (issue 31): 1e8 made a 44-frame build take 100 s, 1e9 stored made add fail.
  refused([](DatabaseOptions& o) { o.transitions.keep_per_frame = 100000000; }, "keep_per_frame");
  refused([](DatabaseOptions& o) { o.transitions.max_per_frame = 1000000000; }, "max_per_frame");
}

TEST(Options, NamedWeightsNeedAndUseTheDefinition) {
  DatabaseOptions o;
  ASSERT_TRUE(options_from_json({{"weights", {{"LeftHand", 0.0}}}}, o, "test").ok());
  ASSERT_FALSE(o.weights.joint.empty());
  EXPECT_TRUE(std::find(o.weights.joint.begin(), o.weights.joint.end(), 0.0) != o.weights.joint.end());
  EXPECT_FALSE(options_from_json({{"weights", {{"NoSuchJoint", 1.0}}}}, o, "test").ok());
  DatabaseOptions own;
  own.retarget = false;
  EXPECT_FALSE(options_from_json({{"weights", {{"LeftHand", 0.0}}}}, own, "test").ok());
}

// Schema 2 (one sigma for all) is not read: the refusal names the command that rebuilds it from
// the sources the file lists. A damaged parameter is refused, naming what is wrong.
TEST(Options, AnOlderSchemaIsRefusedWithItsRebuildCommand) {
  const std::string dir = test::write_sample_clips("options_legacy");
  const std::string db = dir + "/db.sqlite";
  ASSERT_TRUE(build_database(db, {dir}).ok());
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value = '2' WHERE key = 'schema_version'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  auto old = read_database_info(db);
  ASSERT_FALSE(old.ok());
  const std::string m = old.error().message;
  EXPECT_NE(m.find("schema 2, written by an older segue (this segue reads 3)"), std::string::npos) << m;
  EXPECT_NE(m.find("segue build " + db + " " + dir + "/"), std::string::npos) << m;
  EXPECT_NE(m.find("--sigma-rule clip_pairs"), std::string::npos) << m;
  EXPECT_FALSE(add_to_database(db, {dir}).ok());
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value = '3' WHERE key = 'schema_version'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  ASSERT_TRUE(read_database_info(db).ok());
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE meta SET value = '{\"threshold\": -1}' WHERE key = 'parameters'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  auto bad = read_database_info(db);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("threshold must be in (0, 1]"), std::string::npos) << bad.error().message;
}
