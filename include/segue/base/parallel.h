#pragma once
// parallel_for over an index range with plain threads: [begin, end) is cut into one contiguous
// block per thread (at most `threads`, 0 = hardware concurrency, never more than the range /
// min_block). The calling thread takes the first block. `fn(first, last)` must be thread safe.
#include <algorithm>
#include <thread>
#include <vector>

namespace segue {

template <typename Fn>
void parallel_for(long long begin, long long end, long long min_block, int threads, Fn&& fn) {
  const long long n = end - begin;
  if (n <= 0) return;
  long long t = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  t = std::clamp(n / std::max(1LL, min_block), 1LL, t);
  if (t == 1) {
    fn(begin, end);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(t - 1));
  for (long long i = 1; i < t; ++i) pool.emplace_back([&, i] { fn(begin + n * i / t, begin + n * (i + 1) / t); });
  fn(begin, begin + n / t);
  for (auto& th : pool) th.join();
}

}  // namespace segue
