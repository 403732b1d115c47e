// The bounded pair scan (graph/transitions.h, ScanOptions::bounds) writes exactly the database the
// full scan writes: every table, row for row and bit for bit, on the built-in samples, the shared
// Bandai set and a mixed set of files from several sources; and the kernel's early stop never
// changes a value it gives.
#include <sqlite3.h>

#include <random>

#include "segue/database/database.h"
#include "segue/graph/distance.h"
#include "segue/graph/features.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
// Every table of a database as text: its name, then each row (in primary-key order) with every
// column's type and bytes. Two files compare equal exactly when every table holds the same rows.
std::string tables_of(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  std::vector<std::string> names;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name", -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW) names.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  std::string out;
  for (const auto& t : names) {
    out += "table " + t + "\n";
    sqlite3_prepare_v2(db, ("SELECT * FROM " + t + " ORDER BY 1, 2").c_str(), -1, &st, nullptr);
    while (sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        out += std::to_string(sqlite3_column_type(st, c)) + ":";
        const auto* b = static_cast<const char*>(sqlite3_column_blob(st, c));
        out.append(b ? b : "", static_cast<std::size_t>(sqlite3_column_bytes(st, c)));
        out += '|';
      }
      out += '\n';
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

std::string fresh(const std::string& name) {
  const std::string db = test::temp_path("") + name;
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db + ext);
  return db;
}

// Builds `files` with and without bounds; expects the same tables, and that the bounds skipped
// something (or the comparison would not exercise them).
void expect_same_database(const std::string& name, const std::vector<std::string>& files, DatabaseOptions o) {
  const std::string bounded = fresh("segue_bounds_" + name + ".db"), full = fresh("segue_full_" + name + ".db");
  o.bounded_scan = true;  // these sets are smaller than the size bounds start at by default
  auto b = build_database(bounded, files, o);
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  o.full_scan = true;
  o.bounded_scan = false;
  auto f = build_database(full, files, o);
  ASSERT_TRUE(f.ok()) << f.error().to_string();
  long long stopped = 0;
  for (int s = 0; s < DistanceKernel::kStages; ++s) stopped += b->work.stopped[s];
  std::printf("%s: %d frames, %lld transitions; bounded scan skipped %.1f%% of %lld pairs in tiles, %.1f%% of a full scan's work (%.2f s against %.2f s)\n",
              name.c_str(), b->frames, b->transitions, 100.0 * static_cast<double>(stopped) / static_cast<double>(b->work.pairs), b->work.pairs,
              100.0 * b->work.work / static_cast<double>(b->work.pairs), b->times.pairs, f->times.pairs);
  EXPECT_GT(stopped, 0) << name << ": the bounds skipped nothing";
  EXPECT_EQ(f->work.stopped[DistanceKernel::kStages], f->work.pairs) << "--full-scan evaluates every pair";
  EXPECT_EQ(b->transitions, f->transitions);
  EXPECT_EQ(b->candidates, f->candidates);
  EXPECT_TRUE(tables_of(bounded) == tables_of(full)) << name << ": the bounded scan wrote a different database";
}

std::vector<std::string> sample_files() {
  const std::string dir = test::write_sample_clips("segue_bounds_samples");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

// Stopped groups read +inf and hold only pairs above their threshold; every other value is the
// full kernel's, bit for bit, whatever the grouping of rows.
TEST(PairBounds, KernelStopsOnlyAboveThresholdsAndKeepsEveryValue) {
  const Skeleton s = sample_humanoid();
  const Clip a = generate_locomotion(s, builtin_sample_specs()[0], 30), b = generate_locomotion(s, builtin_sample_specs()[3], 30);
  const FrameFeatures f = compute_features(s, {&a, &b});
  const DistanceKernel k(f);
  const int n = f.num_frames, rows = std::min(n, 37), tiles = k.num_tiles();
  const std::size_t ld = static_cast<std::size_t>(tiles) * 16;
  std::vector<float> full(static_cast<std::size_t>(rows) * ld), got(full.size()), thr(full.size()), one(ld);
  k.tiles(0, rows, 0, tiles, full.data(), ld);
  // Rows one at a time give the same bits as rows in the kernel's groups.
  for (int i = 0; i < rows; ++i) {
    k.tiles(i, i + 1, 0, tiles, one.data(), ld);
    for (int j = 0; j < n; ++j) ASSERT_EQ(one[j], full[static_cast<std::size_t>(i) * ld + static_cast<std::size_t>(j)]) << i << "," << j;
  }
  std::mt19937 rng(3);
  std::vector<float> sorted(full.begin(), full.end());
  std::sort(sorted.begin(), sorted.end());
  std::uniform_real_distribution<float> pick(0.0f, 1.0f);
  for (std::size_t q = 0; q < thr.size(); ++q) thr[q] = sorted[pick(rng) * 0.3f * static_cast<float>(sorted.size())];
  std::array<long long, DistanceKernel::kStages + 1> stopped{};
  k.tiles_bounded(0, rows, 0, tiles, thr.data(), ld, got.data(), ld, stopped.data());
  long long skipped = 0, kept = 0;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < n; ++j) {
      const std::size_t q = static_cast<std::size_t>(i) * ld + static_cast<std::size_t>(j);
      if (std::isinf(got[q])) {
        ++skipped;
        EXPECT_GT(full[q], thr[q]) << i << "," << j;
      } else {
        ++kept;
        ASSERT_EQ(got[q], full[q]) << i << "," << j;
      }
    }
  long long counted = 0;
  for (long long c : stopped) counted += c;
  EXPECT_EQ(counted, static_cast<long long>(rows) * tiles * 16);
  EXPECT_GT(skipped, 0);
  EXPECT_GT(kept, 0);
  std::printf("bounded kernel: %lld of %lld pairs stopped early, the rest equal to the full kernel's\n", skipped, skipped + kept);
}

TEST(PairBounds, SameDatabaseAsTheFullScanOnTheSamples) {
  const std::vector<std::string> files = sample_files();
  expect_same_database("samples", files, {});
  DatabaseOptions sigma;
  sigma.transitions.sigma = 0.3;  // one sigma for every pair
  expect_same_database("samples_sigma", files, sigma);
  DatabaseOptions no_connect;
  no_connect.transitions.connect_clips = false;
  no_connect.mirror = true;
  expect_same_database("samples_mirror_no_connect", files, no_connect);
}

TEST(PairBounds, SameDatabaseAsTheFullScanOnBandai) {
  const std::vector<std::string> files = test::bandai_dataset2();
  if (files.empty()) GTEST_SKIP() << "shared data absent";
  expect_same_database("bandai", files, {});
  DatabaseOptions sparse;
  sparse.transitions.frames = TransitionFrames::ContactChanges;
  expect_same_database("bandai_contact_changes", files, sparse);
}

// Transitions at contact changes: the scan over the sparse frames, with every pair a candidate.
TEST(PairBounds, SameDatabaseAsTheFullScanAtContactChanges) {
  DatabaseOptions o;
  o.transitions.frames = TransitionFrames::ContactChanges;
  o.transitions.keep_per_frame = 4;  // so few frames fill no frame's 64: a smaller keep makes the bounds bite
  o.mirror = true;
  expect_same_database("samples_contact_changes", sample_files(), o);
}

// Files from several sources and exporters, retargeted onto the humanoid: CMU through iClone, the
// CMU ASF/AMC original, Mixamo, Bandai's first dataset.
TEST(PairBounds, SameDatabaseAsTheFullScanOnAMixedSet) {
  const std::string root = test::shared_data();
  const std::vector<std::string> want = {"cmu-iclone/002_01.bvh",
                                         "cmu-iclone/007_01.bvh",
                                         "cmu-iclone/007_02.bvh",
                                         "cmu-fairmotion/01_01.amc",
                                         "mixamo-ganimator/Joe_Walk-In-Circle.bvh",
                                         "cmu-daz-ganimator-pr17/08_01_trimmed.bvh",
                                         "bandai-namco/dataset-1_walk_normal_001.bvh",
                                         "bandai-namco/dataset-1_run_normal_001.bvh"};
  std::vector<std::string> files;
  for (const auto& w : want)
    if (fs::exists(root + "/" + w)) files.push_back(root + "/" + w);
  if (files.size() < want.size()) GTEST_SKIP() << "shared data absent";
  expect_same_database("mixed", files, {});
}

// add, bounded, equals a build of every clip (the stored candidates seed the old frames' thresholds).
TEST(PairBounds, BoundedAddEqualsBuild) {
  const std::vector<std::string> files = sample_files();
  ASSERT_GE(files.size(), 4u);
  const std::string one = fresh("segue_bounds_one.db"), steps = fresh("segue_bounds_steps.db");
  DatabaseOptions o;
  o.bounded_scan = true;
  ASSERT_TRUE(build_database(one, files, o).ok());
  ASSERT_TRUE(build_database(steps, {files.begin(), files.end() - 2}, o).ok());
  auto a = add_to_database(steps, {files.end() - 2, files.end()}, o);
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_GT(a->work.old_pairs, 0);
  EXPECT_TRUE(tables_of(one) == tables_of(steps)) << "add wrote a different database than one build";
  // The same at contact changes: the stored candidates go back into the sparse frames' scan.
  o.transitions.frames = TransitionFrames::ContactChanges;
  const std::string one_cc = fresh("segue_bounds_one_cc.db"), steps_cc = fresh("segue_bounds_steps_cc.db");
  ASSERT_TRUE(build_database(one_cc, files, o).ok());
  ASSERT_TRUE(build_database(steps_cc, {files.begin(), files.end() - 2}, o).ok());
  auto c = add_to_database(steps_cc, {files.end() - 2, files.end()}, o);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_TRUE(tables_of(one_cc) == tables_of(steps_cc)) << "add at contact changes wrote a different database than one build";
}
