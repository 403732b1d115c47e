// The database's defaults on data they were not tuned on (docs/motion_database.md, "sigma per pair
// of clips"): the three properties issue 13 asks of them, each on the shared Bandai Namco set.
//   (a) any subset holding at least 2 clips of each kind keeps >= 95% of its frames in the largest
//       strongly connected component, with transitions between every two kinds both ways;
//   (b) whether a candidate between two clips passes the threshold does not depend on what else
//       is in the set;
//   (c) joins synthesized from the database score no worse than with the single sigma of schema 2.
#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "segue/database/database.h"
#include "segue/synth/synthesizer.h"
#include "test_util.h"

using namespace segue;

namespace {

// walk 0, run 1, turn-left 2, turn-right 3 (dataset 2's four kinds)
int kind_of(const std::string& name) {
  return name.find("turn-left") != std::string::npos ? 2 : name.find("turn-right") != std::string::npos ? 3 : name.find("run") != std::string::npos ? 1 : 0;
}
const char* const kKinds[4] = {"walk", "run", "turn-left", "turn-right"};

struct Connectivity {
  double share = 0;  // of frames in the largest component
  long long between[4][4] = {};
};

Connectivity connectivity(const std::string& db, const DatabaseInfo& info) {
  Connectivity c;
  c.share = static_cast<double>(info.frames_in_largest) / info.frames;
  auto m = transition_matrix(db);
  EXPECT_TRUE(m.ok());
  if (!m) return c;
  const std::size_t C = info.clips.size();
  for (std::size_t a = 0; a < C; ++a)
    for (std::size_t b = 0; b < C; ++b) c.between[kind_of(info.clips[a])][kind_of(info.clips[b])] += (*m)[a * C + b];
  return c;
}

// Subsets: case 0 is the one that failed with a single sigma (runs 021-030 with every walk and
// turn); cases 1..10 take, per kind, a random number (2 to all) of its clips.
std::vector<std::string> subset(const std::vector<std::string>& files, int k) {
  std::vector<std::string> out;
  if (k == 0) {
    for (const auto& f : files) {
      const std::string n = std::filesystem::path(f).stem().string();
      const bool late_run = kind_of(n) == 1 && n >= "dataset-2_run_normal_021";
      if (kind_of(n) != 1 || late_run) out.push_back(f);
    }
    return out;
  }
  std::mt19937 rng(static_cast<unsigned>(1000 + k));
  for (int kind = 0; kind < 4; ++kind) {
    std::vector<std::string> mine;
    for (const auto& f : files)
      if (kind_of(std::filesystem::path(f).stem().string()) == kind) mine.push_back(f);
    std::shuffle(mine.begin(), mine.end(), rng);
    const int n = std::uniform_int_distribution<int>(2, static_cast<int>(mine.size()))(rng);
    out.insert(out.end(), mine.begin(), mine.begin() + n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(DatabaseDefaults, AnySubsetWithTwoClipsOfEachKindStaysConnected) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  for (int k = 0; k <= 10; ++k) {
    const std::vector<std::string> set = subset(files, k);
    const std::string db = test::temp_path("defaults_a.sqlite");
    auto info = build_database(db, set);
    ASSERT_TRUE(info.ok()) << info.error().to_string();
    const Connectivity c = connectivity(db, *info);
    int counts[4] = {};
    for (const auto& n : info->clips) ++counts[kind_of(n)];
    long long fewest = -1;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        EXPECT_GT(c.between[a][b], 0) << "case " << k << ": " << kKinds[a] << " -> " << kKinds[b];
        fewest = fewest < 0 ? c.between[a][b] : std::min(fewest, c.between[a][b]);
      }
    std::printf(
        "case %2d: %2d walks, %2d runs, %2d turn-left, %2d turn-right: %5d frames, %.1f%% in the largest component, sigma median %.3g, "
        "fewest transitions between two kinds %lld\n",
        k, counts[0], counts[1], counts[2], counts[3], info->frames, 100 * c.share, info->sigma, fewest);
    EXPECT_GE(c.share, 0.95) << "case " << k;
  }
}

// (b) A set of Bandai clips alone, and again with clips of other styles and skeletons added
// (Bandai dataset 1, CMU through three exporters, Mixamo; each retargeted onto the humanoid): every
// candidate between the original clips is on the same side of the threshold in both. The frame
// limits are off (keep_per_frame, max_per_frame 0), and so are the rules that look past one pair
// of clips (connect, dead ends): what remains of the transitions is exactly the threshold's cut.
TEST(DatabaseDefaults, AThresholdCutDoesNotDependOnTheOtherClips) {
  const std::vector<std::string> bandai = test::bandai_dataset2();
  if (bandai.empty()) GTEST_SKIP() << "shared data absent";
  const std::string root = test::shared_data();
  std::vector<std::string> base;
  for (int kind = 0; kind < 4; ++kind) {
    int n = 0;
    for (const auto& f : bandai)
      if (kind_of(std::filesystem::path(f).stem().string()) == kind && n < 5) base.push_back(f), ++n;
  }
  std::vector<std::string> more = base;
  for (const auto& e : std::filesystem::directory_iterator(root + "/bandai-namco"))
    if (e.path().filename().string().rfind("dataset-1_", 0) == 0) more.push_back(e.path().string());
  for (const char* f : {"/cmu-iclone/002_02.bvh", "/cmu-iclone/002_03.bvh", "/cmu-daz-ganimator-pr17/08_01_trimmed.bvh",
                        "/mixamo-ganimator/Joe_Walk-In-Circle.bvh", "/mixamo-ganimator/Joe_Salsa-Dancing-6.bvh"})
    if (std::filesystem::exists(root + f)) more.push_back(root + f);
  ASSERT_GT(more.size(), base.size() + 8);

  const auto cut = [&](const std::vector<std::string>& files, SigmaRule rule, const std::string& name) {
    DatabaseOptions o;
    o.transitions.sigma_rule = rule;
    o.transitions.keep_per_frame = 0;
    o.transitions.max_per_frame = 0;
    o.transitions.connect_clips = false;
    o.transitions.prune_dead_ends = false;
    const std::string db = test::temp_path(name);
    auto info = build_database(db, files, o);
    EXPECT_TRUE(info.ok()) << info.error().to_string();
    std::set<std::tuple<std::string, int, std::string, int>> kept;
    if (!info) return kept;
    auto m = load_database(db);
    EXPECT_TRUE(m.ok());
    if (!m) return kept;
    const std::set<std::string> originals = [&] {
      std::set<std::string> s;
      for (const auto& f : base) s.insert(std::filesystem::path(f).stem().string());
      return s;
    }();
    for (const Transition& t : m->transitions) {
      const int a = m->clip_of(t.from), b = m->clip_of(t.to);
      const std::string& ca = m->info.clips[a];
      const std::string& cb = m->info.clips[b];
      if (originals.count(ca) && originals.count(cb)) kept.insert({ca, t.from - m->info.clip_first_row[a], cb, t.to - m->info.clip_first_row[b]});
    }
    std::printf("%s: %zu clips, sigma %s%.3g, %zu transitions between the %zu original clips\n", name.c_str(), info->clips.size(),
                info->sigma_per_pair ? "median " : "", info->sigma, kept.size(), base.size());
    return kept;
  };
  const auto alone = cut(base, SigmaRule::Variation, "b_alone.sqlite"), with = cut(more, SigmaRule::Variation, "b_with_others.sqlite");
  std::vector<std::tuple<std::string, int, std::string, int>> differ;
  std::set_symmetric_difference(alone.begin(), alone.end(), with.begin(), with.end(), std::back_inserter(differ));
  EXPECT_FALSE(alone.empty());
  EXPECT_EQ(differ.size(), 0u) << "transitions between the original clips that other clips changed";
  // The single sigma of schema 2, for the record (not a requirement): the other clips move it.
  const auto old_alone = cut(base, SigmaRule::ClipPairs, "b_old_alone.sqlite"), old_with = cut(more, SigmaRule::ClipPairs, "b_old_with_others.sqlite");
  std::vector<std::tuple<std::string, int, std::string, int>> old_differ;
  std::set_symmetric_difference(old_alone.begin(), old_alone.end(), old_with.begin(), old_with.end(), std::back_inserter(old_differ));
  std::printf("candidates between the original clips that changed side when other clips were added: per pair of clips %zu of %zu, single sigma %zu of %zu\n",
              differ.size(), alone.size(), old_differ.size(), std::max(old_alone.size(), old_with.size()));
}

// (c) Random walks from the same seeds on the whole Bandai set, built per pair of clips and with the
// single sigma: joins of each kind (walk to walk, run to run, between walks and runs) score no
// worse on average. The overall mean is not compared: walks that stay among the runs (which the
// single sigma made sparse) take more run joins, and a run's join scores higher than a walk's
// against the same p99.
TEST(DatabaseDefaults, JoinsScoreNoWorseThanWithOneSigma) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  struct Tally {
    double sum[3] = {};
    int n[3] = {};
  };
  const auto walks = [&](SigmaRule rule, const std::string& name) {
    DatabaseOptions o;
    o.transitions.sigma_rule = rule;
    const std::string db = test::temp_path(name);
    Tally t;
    auto info = build_database(db, files, o);
    EXPECT_TRUE(info.ok()) << info.error().to_string();
    if (!info) return t;
    auto m = load_database(db);
    EXPECT_TRUE(m.ok());
    if (!m) return t;
    // Walks start walking (DatabaseRows::start_near_speed): every other seed starts in a run,
    // so both kinds of motion and the joins between them are compared.
    std::string run_clip;
    for (const std::string& c : m->info.clips)
      if (run_clip.empty() && kind_of(c) == 1) run_clip = c;
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      SynthOptions so;
      so.mode = SynthMode::Random;
      so.seconds = 30;
      so.seed = seed;
      if (seed % 2 == 0) so.clip = run_clip;
      auto r = synthesize(*m, so);
      EXPECT_TRUE(r.ok());
      if (!r) continue;
      for (const UsedTransition& u : r->report.transitions) {
        const bool ra = kind_of(u.from_clip) == 1, rb = kind_of(u.to_clip) == 1;
        const int k = ra && rb ? 1 : !ra && !rb ? 0 : 2;
        t.sum[k] += u.discontinuity;
        ++t.n[k];
      }
    }
    return t;
  };
  const Tally old_t = walks(SigmaRule::ClipPairs, "c_one_sigma.sqlite"), new_t = walks(SigmaRule::Variation, "c_per_pair.sqlite");
  const char* names[3] = {"walk to walk", "run to run", "walk and run"};
  double old_mix = 0, new_mix = 0;
  int total = 0;
  for (int k = 0; k < 3; ++k) {
    const double o = old_t.n[k] ? old_t.sum[k] / old_t.n[k] : 0, n = new_t.n[k] ? new_t.sum[k] / new_t.n[k] : 0;
    std::printf("%-13s one sigma: %4d joins, mean discontinuity %.3f; per pair of clips: %4d joins, mean %.3f\n", names[k], old_t.n[k], o, new_t.n[k], n);
    old_mix += o * old_t.n[k];
    new_mix += n * old_t.n[k];
    total += old_t.n[k];
    // Kinds of join both databases take often enough to average; 5% is the spread between seed sets.
    if (old_t.n[k] >= 30 && new_t.n[k] >= 30) {
      EXPECT_LE(n, o * 1.05) << names[k];
    }
  }
  ASSERT_GT(total, 0);
  std::printf("weighted as the single sigma's joins: one sigma %.3f, per pair of clips %.3f\n", old_mix / total, new_mix / total);
  EXPECT_LE(new_mix / total, old_mix / total * 1.03);
}
