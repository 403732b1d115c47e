// Pose clusters (graph/clusters.h) and the actions they group options into (database/actions.h).
#include "segue/graph/clusters.h"

#include <set>

#include "segue/database/actions.h"
#include "test_util.h"

using namespace segue;

TEST(Clusters, AgreementOfKnownPartitions) {
  const std::vector<int> a = {0, 0, 1, 1, 2, 2}, same = {5, 5, 7, 7, 9, 9}, one = {0, 0, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(cluster_agreement(a, same).adjusted_rand, 1.0);
  EXPECT_DOUBLE_EQ(cluster_agreement(a, same).purity, 1.0);
  EXPECT_NEAR(cluster_agreement(one, a).purity, 1.0 / 3, 1e-12);
  // Hubert and Arabie's example-sized check: a split of one class lowers ARI below 1 but above 0.
  const std::vector<int> split = {0, 1, 2, 2, 3, 3};
  const double ari = cluster_agreement(split, a).adjusted_rand;
  EXPECT_GT(ari, 0.3);
  EXPECT_LT(ari, 1.0);
}

// The clusters depend on the features alone: the seeding's sums are split in fixed chunks and
// the means by dimension, so any number of threads gives the same clusters (a database built
// with --jobs 1, 2 or across MPI ranks holds the same cluster table). More frames than one chunk.
TEST(Clusters, TheSameClustersForAnyNumberOfThreads) {
  const Skeleton s = sample_humanoid();
  std::vector<Clip> clips;
  for (int speed = 0; speed < 6; ++speed)
    for (const auto& spec : builtin_sample_specs()) clips.push_back(generate_locomotion(s, spec, 30 + 10 * speed));
  std::vector<const Clip*> ptrs;
  for (const Clip& c : clips) ptrs.push_back(&c);
  const FrameFeatures f = compute_features(s, ptrs);
  ASSERT_GT(f.num_frames, 2 * 4096);  // three chunks or more
  ClusterOptions o;
  o.threads = 1;
  const PoseClusters one = cluster_poses(f, o);
  for (const int t : {2, 3, 7}) {
    o.threads = t;
    const PoseClusters many = cluster_poses(f, o);
    EXPECT_EQ(many.of, one.of) << t << " threads";
    EXPECT_EQ(many.iterations, one.iterations) << t << " threads";
  }
  for (const int size : one.size) EXPECT_GT(size, 0);
}

TEST(Clusters, ActionsPartitionTheOptionsAtEveryFrame) {
  const std::string dir = test::write_sample_clips("clusters_sample");
  const std::string path = dir + "/db.sqlite";
  auto b = build_database(path, {dir});
  ASSERT_TRUE(b.ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(db->clusters, cluster_count({}, db->info.frames));
  std::vector<int> size(static_cast<std::size_t>(db->clusters), 0);
  for (const int c : db->cluster) ++size[c];
  for (const int s : size) EXPECT_GT(s, 0);
  int frames = 0;
  for (int r = 0; r < db->info.frames; ++r) {
    if (db->component[r] != 0) continue;
    std::set<int> transitions;
    for (const Transition& t : db->transitions)
      if (t.from == r && db->component[t.to] == 0) transitions.insert(t.to);
    const std::vector<Action> actions = actions_at(*db, r);
    std::set<int> grouped;
    std::set<std::vector<int>> paths;
    for (const Action& a : actions) {
      EXPECT_TRUE(paths.insert(a.path).second) << "two actions with one cluster path";
      for (std::size_t k = 0; k < a.targets.size(); ++k) {
        if (a.targets[k] != kPlayOn) {
          EXPECT_TRUE(grouped.insert(a.targets[k]).second);
        }
        if (k) {
          EXPECT_GE(a.probability[k - 1], a.probability[k]);
        }
      }
    }
    EXPECT_EQ(grouped, transitions) << "row " << r;
    frames += !transitions.empty();
  }
  EXPECT_GT(frames, 50);
}

// On the Bandai set: no cluster mixes runs and walks, and the options at a frame come down to a
// handful of actions.
TEST(Clusters, BandaiClustersSeparateRunsFromWalksAndFewActionsRemain) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  const std::string path = test::temp_path("clusters_bandai.sqlite");
  ASSERT_TRUE(build_database(path, files).ok());
  auto db = load_database(path);
  ASSERT_TRUE(db.ok());
  std::vector<int> runs(db->cluster.size());
  for (std::size_t r = 0; r < runs.size(); ++r) runs[r] = db->info.clips[db->clip_of(static_cast<int>(r))].find("run") != std::string::npos;
  const ClusterAgreement a = cluster_agreement(db->cluster, runs);
  const ActionCounts n = count_actions(*db);
  std::printf("bandai: %d clusters, purity against run/walk %.4f, ARI %.3f; %.2f options -> %.2f actions per frame\n", db->clusters, a.purity, a.adjusted_rand,
              n.options, n.actions);
  EXPECT_GE(a.purity, 0.99);
  EXPECT_LT(n.actions, n.options / 2.5);
}
