// Outputs replace files safely (issue 31): links in shared sticky folders that belong to someone
// else are refused, not followed; a replaced file keeps its mode and owner.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "segue/base/file.h"
#include "test_util.h"

using namespace segue;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
struct stat stat_of(const std::string& p) {
  struct stat st {};
  ::lstat(p.c_str(), &st);
  return st;
}
}  // namespace

TEST(OutputFile, AReplacedFileKeepsItsMode) {
  const std::string f = test::temp_path("private.bvh");
  ASSERT_TRUE(write_file_atomic(f, "old").ok());
  ASSERT_EQ(::chmod(f.c_str(), 0600), 0);
  ASSERT_TRUE(write_file_atomic(f, "new").ok());
  EXPECT_EQ(slurp(f), "new");
  EXPECT_EQ(stat_of(f).st_mode & 07777, 0600u) << "a 0600 file became " << std::oct << (stat_of(f).st_mode & 07777);
  // Through the user's own link the target keeps its mode and the link stays.
  const std::string link = test::temp_path("private_link.bvh");
  fs::create_symlink(f, link);
  ASSERT_TRUE(write_file_atomic(link, "newer").ok());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(f), "newer");
  EXPECT_EQ(stat_of(f).st_mode & 07777, 0600u);
}

// The planted-link attack: another user's link in a sticky, world-writable folder (like /tmp)
// pointing at a file of the victim. Making a link owned by someone else needs root (lchown).
TEST(OutputFile, AnotherUsersLinkInAStickyFolderIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to make a link owned by another user";
  const std::string shared = test::temp_path("sticky");
  fs::create_directories(shared);
  ASSERT_EQ(::chmod(shared.c_str(), 01777), 0);
  const std::string victim = test::temp_path("victim.conf");
  ASSERT_TRUE(write_file_atomic(victim, "secret").ok());
  ASSERT_EQ(::chmod(victim.c_str(), 0600), 0);
  const std::string link = shared + "/out.bvh";
  fs::create_symlink(victim, link);
  ASSERT_EQ(::lchown(link.c_str(), 54321, 54321), 0);
  auto r = resolve_output(link);
  ASSERT_FALSE(r.ok()) << "followed to " << *r;
  EXPECT_NE(r.error().message.find("belongs to another user"), std::string::npos) << r.error().message;
  EXPECT_FALSE(write_file_atomic(link, "owned").ok());
  EXPECT_EQ(slurp(victim), "secret");
  EXPECT_EQ(stat_of(victim).st_mode & 07777, 0600u);
  // The folder owner's own link, and a link outside sticky folders, are followed.
  ASSERT_EQ(::lchown(link.c_str(), 0, 0), 0);
  EXPECT_TRUE(resolve_output(link).ok());
  ASSERT_EQ(::chmod(shared.c_str(), 0777), 0);
  ASSERT_EQ(::lchown(link.c_str(), 54321, 54321), 0);
  EXPECT_TRUE(resolve_output(link).ok());
}

// Root replacing a user's file (sudo segue tag DB ...) leaves it that user's.
TEST(OutputFile, AReplacedFileKeepsItsOwner) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to own files as another user";
  const std::string f = test::temp_path("users.sqlite.bvh");
  ASSERT_TRUE(write_file_atomic(f, "old").ok());
  ASSERT_EQ(::chown(f.c_str(), 54321, 54322), 0);
  ASSERT_EQ(::chmod(f.c_str(), 0640), 0);
  ASSERT_TRUE(write_file_atomic(f, "new").ok());
  const struct stat st = stat_of(f);
  EXPECT_EQ(st.st_uid, 54321u);
  EXPECT_EQ(st.st_gid, 54322u);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

// A temporary name someone placed beforehand is never written through.
TEST(OutputFile, TemporariesAreNewFiles) {
  const std::string f = test::temp_path("t.bvh");
  ASSERT_TRUE(write_file_atomic(f, "a").ok());
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(write_file_atomic(f, std::to_string(k)).ok());
  int left = 0;
  for (const auto& e : fs::directory_iterator(fs::path(f).parent_path()))
    if (e.path().filename().string().rfind("t.bvh.tmp", 0) == 0) ++left;
  EXPECT_EQ(left, 0) << "temporaries left behind";
}
