#pragma once
// The one way segue splits work over threads: parallel_for over an index range with plain
// threads. [begin, end) is cut into one contiguous block per thread (at most `threads`, 0 =
// hardware concurrency, never more than the range / min_block). The calling thread takes the
// first block. `fn(first, last)` must be thread safe. An exception thrown by any block (for
// example std::bad_alloc) is rethrown on the calling thread after every thread has joined, so a
// failure in a worker is reported like one on the caller, never std::terminate.
//
// Work that is uneven per item (blocks of a pair scan) is balanced by calling parallel_for over
// worker indexes [0, threads) with min_block 1, each worker taking items from a shared atomic
// counter.
#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace segue {

// The number of threads `requested` means: itself when positive, else the hardware concurrency.
inline int worker_threads(int requested) { return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

template <typename Fn>
void parallel_for(long long begin, long long end, long long min_block, int threads, Fn&& fn) {
  const long long n = end - begin;
  if (n <= 0) return;
  long long t = worker_threads(threads);
  t = std::clamp(n / std::max(1LL, min_block), 1LL, t);
  if (t == 1) {
    fn(begin, end);
    return;
  }
  std::exception_ptr failure;
  std::mutex failure_mu;
  const auto guarded = [&](long long first, long long last) {
    try {
      fn(first, last);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mu);
      if (!failure) failure = std::current_exception();
    }
  };
  // A thread that cannot be started (no memory for its stack) leaves its blocks to the caller:
  // a joinable std::thread destroyed by an exception would std::terminate the process instead.
  std::vector<std::thread> pool;
  long long started = 1;
  try {
    pool.reserve(t - 1);
    for (long long i = 1; i < t; ++i, ++started) pool.emplace_back([&, i] { guarded(begin + n * i / t, begin + n * (i + 1) / t); });
  } catch (...) {}
  guarded(begin, begin + n / t);
  for (long long i = started; i < t; ++i) guarded(begin + n * i / t, begin + n * (i + 1) / t);
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace segue
