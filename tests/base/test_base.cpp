// base/: error.h, markup.h, big_buffer.h, parallel.h (one file for the small header-only pieces).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <fstream>
#include <new>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "segue/base/big_buffer.h"
#include "segue/base/error.h"
#include "segue/base/markup.h"
#include "segue/base/parallel.h"
#include "segue/base/text.h"

using namespace segue;

TEST(Error, ToStringLeavesOutWhatIsUnknown) {
  EXPECT_EQ(Error("expected OFFSET", "a.bvh", 3, 7).to_string(), "a.bvh: line 3, column 7: expected OFFSET");
  EXPECT_EQ(Error("no frames", "a.bvh").to_string(), "a.bvh: no frames");
  EXPECT_EQ(Error("out of memory").to_string(), "out of memory");
}

TEST(Error, ResultHoldsAValueOrAnError) {
  Result<int> ok = 4;
  Result<int> bad = Error("nope");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 4);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "nope");
  Status s = Ok{};
  EXPECT_TRUE(s.ok());
}

TEST(Markup, EscapesTheFiveSpecialCharactersItMust) {
  EXPECT_EQ(markup_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c'");
  EXPECT_EQ(markup_escape(""), "");
}

TEST(BigBuffer, LargeBlocksAreHugePageAlignedAndUsable) {
  BigVector<double> v(std::size_t{1} << 20);  // 8 MiB: the huge-page path
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % (std::size_t{2} << 20), 0u);
  std::iota(v.begin(), v.end(), 0.0);
  EXPECT_EQ(v.back(), static_cast<double>(v.size() - 1));
  BigVector<int> small(10, 7);  // operator new
  EXPECT_EQ(small[9], 7);
}

TEST(Parallel, EveryIndexExactlyOnceWhateverTheThreads) {
  for (const int threads : {0, 1, 2, 3, 8})
    for (const long long n : {0LL, 1LL, 5LL, 1000LL}) {
      std::vector<std::atomic<int>> seen(static_cast<std::size_t>(n));
      parallel_for(0, n, 1, threads, [&](long long a, long long b) {
        for (long long i = a; i < b; ++i) seen[i]++;
      });
      for (long long i = 0; i < n; ++i) ASSERT_EQ(seen[i].load(), 1) << threads << " threads, n " << n << ", i " << i;
    }
  EXPECT_EQ(worker_threads(3), 3);
  EXPECT_GE(worker_threads(0), 1);
}

TEST(Parallel, AFailureInAWorkerReachesTheCaller) {
  // The block of the last worker throws: the caller sees the exception, not std::terminate.
  EXPECT_THROW(parallel_for(0, 100, 1, 4,
                            [](long long a, long long b) {
                              if (b == 100 && a > 0) throw std::bad_alloc();
                            }),
               std::bad_alloc);
  EXPECT_THROW(parallel_for(0, 100, 1, 4,
                            [](long long a, long long) {
                              if (a == 0) throw std::runtime_error("caller's block");
                            }),
               std::runtime_error);
}

// Threads that cannot be started (no address space for their stacks) leave their blocks to the
// caller: every item is still done, and the process does not std::terminate (issue 17: "terminate
// called without an active exception" when memory ran out with several threads).
TEST(Parallel, BlocksOfThreadsThatCannotStartRunOnTheCaller) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "an address-space limit breaks AddressSanitizer's shadow memory";
#else
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::ifstream statm("/proc/self/statm");
    long pages = 0;
    statm >> pages;
    const rlim_t now = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGE_SIZE));
    const rlimit lim{now + (4u << 20), now + (4u << 20)};  // room for small allocations, not an 8 MB stack
    ::setrlimit(RLIMIT_AS, &lim);
    std::vector<int> done(1000, 0);
    parallel_for(0, 1000, 1, 8, [&](long long a, long long b) {
      for (long long i = a; i < b; ++i) done[i] = 1;
    });
    int sum = 0;
    for (int d : done) sum += d;
    ::_exit(sum == 1000 ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
#endif
}

TEST(Text, AsciiCaseFoldingOnlyTouchesLetters) {
  EXPECT_TRUE(iequals("Xposition", "XPOSITION"));
  EXPECT_TRUE(iequals("", ""));
  EXPECT_FALSE(iequals("Xposition", "Xpositio"));
  // Only A-Z fold: '[' and '{' (0x5B, 0x7B), digits and control bytes stay apart.
  EXPECT_FALSE(iequals("[", "{"));
  EXPECT_FALSE(iequals("1", "\x11"));
  EXPECT_EQ(ascii_lowercase("CC_Base_L_Foot \xc3\x89"), "cc_base_l_foot \xc3\x89");  // UTF-8 left as it is
}

TEST(Text, LowerExtensionIsTheLastComponentsOwn) {
  EXPECT_EQ(lower_extension("clips/Walk.BVH"), ".bvh");
  EXPECT_EQ(lower_extension("a.b/c"), "");
  EXPECT_EQ(lower_extension("archive.tar.GZ"), ".gz");
  EXPECT_EQ(lower_extension(".hidden"), "");
  EXPECT_EQ(lower_extension("dir/.hidden"), "");
  EXPECT_EQ(lower_extension("noext"), "");
  EXPECT_EQ(lower_extension(""), "");
}
