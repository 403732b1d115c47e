// The motion archive: incremental indexing, unreadable files, foreign catalogs, the HTML view.
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>
#include <sstream>

#include "segue/archive/catalog.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
std::string fresh_dir(const std::string& name) {
  const std::string d = test::temp_path("") + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
// Rows without anything that depends on when the index ran.
std::string dump(const std::vector<CatalogEntry>& rows) {
  std::ostringstream o;
  for (const auto& e : rows)
    o << e.path << '|' << e.category << '|' << e.size << '|' << e.hash << '|' << e.format << '|' << e.family << '|' << e.joints << '|' << e.frames << '|'
      << e.fps << '|' << e.duration << '|' << e.mapping << '|' << e.error << '\n';
  return o.str();
}
void write_samples(const std::string& dir) {
  const Skeleton s = sample_humanoid();
  for (const auto& spec : builtin_sample_specs()) {
    fs::create_directories(dir + "/" + (spec.gait == Gait::Run ? "run" : "walk"));
    ASSERT_TRUE(
        save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), dir + "/" + (spec.gait == Gait::Run ? "run/" : "walk/") + spec.name + ".bvh").ok());
  }
}
}  // namespace

TEST(Archive, ForeignOrMissingCatalogIsRefused) {
  const std::string d = fresh_dir("segue_archive_foreign");
  const std::string text = d + "/not_a_db.sqlite";
  std::ofstream(text) << "hello, this is not SQLite\n";
  auto r = index_archive(d, text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().to_string().find("not_a_db.sqlite"), std::string::npos);
  auto l = list_archive(d + "/none.sqlite");
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.error().message.find("no catalog"), std::string::npos);
  EXPECT_FALSE(index_archive(d + "/no/such/dir", d + "/c.sqlite").ok());
}

TEST(Archive, IncrementalIndexRecordsUnreadableFilesAndKeepsTheRest) {
  const std::string root = fresh_dir("segue_archive_lib");
  write_samples(root);
  fs::copy_file(test::fixture("good/tiny.asf"), root + "/walk/tiny.asf");
  fs::copy_file(test::fixture("good/tiny_01.amc"), root + "/walk/tiny_01.amc");
  const std::string cat = fresh_dir("segue_archive_cat") + "/catalog.sqlite";
  auto a = index_archive(root, cat);
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ(a->scanned, 7);
  EXPECT_EQ(a->read, 7);
  EXPECT_EQ(a->failed, 0);
  auto first = list_archive(cat);
  ASSERT_TRUE(first.ok());
  const auto run = std::find_if(first->begin(), first->end(), [](const CatalogEntry& e) { return e.path == "run/run.bvh"; });
  ASSERT_NE(run, first->end());
  EXPECT_EQ(run->category, "run");
  EXPECT_EQ(run->joints, 21);
  EXPECT_EQ(run->frames, 150);
  EXPECT_EQ(run->mapping, "21/22");
  const auto amc = std::find_if(first->begin(), first->end(), [](const CatalogEntry& e) { return e.path == "walk/tiny_01.amc"; });
  ASSERT_NE(amc, first->end());
  EXPECT_EQ(amc->format, "asf+amc");
  EXPECT_EQ(amc->mapping, "no");  // the tiny test skeleton is not a humanoid

  // Nothing changed: nothing is read, the catalog is the same.
  auto b = index_archive(root, cat);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->read, 0);
  EXPECT_EQ(b->unchanged, 7);
  const auto again = list_archive(cat);
  EXPECT_EQ(dump(*again), dump(*first));

  // Corrupt one file mid-way, make another unreadable, add one, remove one.
  {
    std::string t;
    std::ifstream in(root + "/walk/walk.bvh");
    std::stringstream ss;
    ss << in.rdbuf();
    t = ss.str();
    std::ofstream(root + "/walk/walk.bvh", std::ios::trunc) << t.substr(0, t.size() / 2);
  }
  fs::remove(root + "/walk/idle.bvh");
  fs::create_symlink(root + "/nowhere.bvh", root + "/walk/idle.bvh");  // dangling: cannot be opened
  fs::remove(root + "/run/run.bvh");
  fs::copy_file(test::fixture("bad/27_too_few_values.bvh"), root + "/run/broken.bvh");
  auto c = index_archive(root, cat);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_EQ(c->read, 3);     // walk.bvh (changed), idle.bvh (now a link), broken.bvh (new)
  EXPECT_EQ(c->removed, 1);  // run.bvh
  EXPECT_EQ(c->failed, 3);
  auto rows = list_archive(cat);
  ASSERT_TRUE(rows.ok());
  std::map<std::string, CatalogEntry> by;
  for (const auto& e : *rows) by[e.path] = e;
  EXPECT_EQ(by.count("run/run.bvh"), 0u);
  EXPECT_NE(by["walk/walk.bvh"].error.find("line"), std::string::npos) << by["walk/walk.bvh"].error;
  EXPECT_NE(by["walk/idle.bvh"].error.find("cannot open"), std::string::npos) << by["walk/idle.bvh"].error;
  EXPECT_NE(by["run/broken.bvh"].error.find("expected 9 values"), std::string::npos);
  EXPECT_TRUE(by["walk/walk_turn_left.bvh"].error.empty());
  EXPECT_EQ(by["walk/walk_turn_left.bvh"].frames, 240);
  ListFilter only_run;
  only_run.category = "run";
  const auto runs = list_archive(cat, only_run);
  EXPECT_EQ(runs->size(), 1u);
}

TEST(Archive, SharedFolderIndexedTwiceGivesTheSameCatalog) {
  const std::string root = test::shared_data();
  if (root.empty()) GTEST_SKIP() << "shared data absent";
  const std::string cat = fresh_dir("segue_archive_shared") + "/shared.sqlite";
  auto a = index_archive(root, cat);
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ(a->scanned, 120);
  EXPECT_EQ(a->failed, 1);  // malformed/
  const auto rows1 = list_archive(cat);
  const std::string first = dump(*rows1);
  auto b = index_archive(root, cat);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->read, 0);
  const auto rows2 = list_archive(cat);
  EXPECT_EQ(dump(*rows2), first);
  // Families: the nine of SOURCES.md and more signatures (end-site and root variants).
  std::set<int> joint_counts;
  const auto all = list_archive(cat);
  ASSERT_TRUE(all.ok());
  for (const auto& e : *all)
    if (e.error.empty()) joint_counts.insert(e.joints);
  for (int n : {19, 22, 31, 43, 55, 56, 65, 100, 101}) EXPECT_EQ(joint_counts.count(n), 1u) << n;
  const std::string html = fresh_dir("segue_archive_html");
  ASSERT_TRUE(write_archive_html(cat, html).ok());
  std::ifstream in(html + "/index.html");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_NE(page.find("id=\"cat-bandai-namco\""), std::string::npos);
  EXPECT_NE(page.find("merge-conflict"), std::string::npos);

  // Headless Chromium opens it with no console errors, and takes a screenshot.
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) GTEST_SKIP() << "chromium absent";
  const std::string shot = html + "/shot.png", log = html + "/chromium.log";
  const std::string cmd =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
      "--disable-component-update --disable-sync --user-data-dir=" +
      html +
      "/profile --enable-logging=stderr --v=0 "
      "--window-size=1280,2000 --screenshot=" +
      shot + " file://" + html + "/index.html >" + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_GT(fs::file_size(shot), 10000u);
  std::ifstream lg(log);
  std::string line;
  while (std::getline(lg, line)) EXPECT_EQ(line.find("CONSOLE"), std::string::npos) << line;
}

// A first index killed half-way (here: the process ends inside the progress callback, after the
// first file) leaves no catalog, or a whole one: the next index and list work (they refused the
// half-made catalog for ever, "not a segue archive catalog: it is a segue archive catalog").
TEST(Archive, AnInterruptedFirstIndexLeavesAUsableCatalog) {
  const std::string d = fresh_dir("segue_archive_killed");
  const Skeleton s = sample_humanoid();
  for (const auto& spec : builtin_sample_specs())
    ASSERT_TRUE(save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), d + "/" + spec.name + ".bvh").ok());
  const std::string cat = d + "/catalog.sqlite";
  const pid_t child = ::fork();
  if (child == 0) {
    IndexOptions o;
    o.progress = [](int done, int) {
      if (done == 1) ::_exit(9);
    };
    (void)index_archive(d, cat, o);
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 9) << "the child was to die mid-index";
  auto l = list_archive(cat);
  ASSERT_TRUE(l.ok()) << l.error().to_string();
  EXPECT_TRUE(l->empty()) << "the killed index's transaction is not there";
  auto r = index_archive(d, cat);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->scanned, static_cast<int>(builtin_sample_specs().size()));
  for (const auto& e : std::filesystem::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".new-"), std::string::npos) << e.path();
}
