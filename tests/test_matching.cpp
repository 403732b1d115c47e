// Motion matching: the feature schema, features, the exact search, the feature table in the
// database and the controller.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "segue/match/features.h"
#include "segue/match/schema.h"
#include "segue/match/search.h"
#include "test_util.h"

namespace segue {
namespace {

// Rows of smooth features (a random walk per dimension, as consecutive frames are), with blocked
// runs, and queries near rows or anywhere.
struct Synthetic {
  int rows = 0, values = 0;
  std::vector<float> f;
  std::vector<std::uint8_t> allowed;
};
Synthetic synthetic(int rows, int values, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> step(0, 0.08f);
  Synthetic s{rows, values, std::vector<float>(static_cast<std::size_t>(rows) * static_cast<std::size_t>(values)), std::vector<std::uint8_t>(static_cast<std::size_t>(rows), 1)};
  std::vector<float> x(static_cast<std::size_t>(values), 0);
  for (int r = 0; r < rows; ++r) {
    if (rng() % 400 == 0)  // a new clip: somewhere else
      for (auto& v : x) v = std::normal_distribution<float>(0, 1)(rng);
    for (int j = 0; j < values; ++j) {
      x[static_cast<std::size_t>(j)] += step(rng);
      s.f[static_cast<std::size_t>(r) * static_cast<std::size_t>(values) + static_cast<std::size_t>(j)] = x[static_cast<std::size_t>(j)];
    }
    if (rng() % 97 == 0)  // a blocked run (a clip's end, an excluded range)
      for (int k = 0; k < 1 + static_cast<int>(rng() % 40) && r + k < rows; ++k) s.allowed[static_cast<std::size_t>(r + k)] = 0;
  }
  return s;
}

TEST(MatchIndex, SameAnswerAsBruteForceOnThousandsOfQueries) {
  for (const int values : {5, 27, 40}) {
    const Synthetic s = synthetic(20000, values, 11 + static_cast<std::uint64_t>(values));
    const MatchIndex idx(s.f, values, s.allowed);
    std::mt19937_64 rng(5);
    int jumped = 0;
    for (int q = 0; q < 3000; ++q) {
      const int near = static_cast<int>(rng() % static_cast<std::uint64_t>(s.rows));
      std::vector<float> query(static_cast<std::size_t>(values));
      for (int j = 0; j < values; ++j)
        query[static_cast<std::size_t>(j)] = q % 3 == 0 ? std::normal_distribution<float>(0, 1.5f)(rng)
                                                        : s.f[static_cast<std::size_t>(near) * static_cast<std::size_t>(values) + static_cast<std::size_t>(j)] + std::normal_distribution<float>(0, 0.1f)(rng);
      const int cur = static_cast<int>(rng() % static_cast<std::uint64_t>(s.rows));
      const float bias = q % 4 == 0 ? 0.0f : 0.05f;
      const MatchIndex::Match inc = q % 5 == 0 ? MatchIndex::Match{} : MatchIndex::Match{cur, idx.cost(cur, query)};
      const auto a = idx.search(query, bias, cur - 10, cur + 10, inc);
      const auto b = idx.brute_force(query, bias, cur - 10, cur + 10, inc);
      ASSERT_EQ(a.row, b.row) << "query " << q << " values " << values;
      ASSERT_EQ(a.cost, b.cost) << "query " << q;
      if (a.row != inc.row) ++jumped;
      if (a.row >= 0 && a.row != inc.row) {
        EXPECT_TRUE(idx.allowed(a.row));
        EXPECT_TRUE(a.row < cur - 10 || a.row > cur + 10);
      }
    }
    EXPECT_GT(jumped, 1000);  // the searches found other rows, not only the incumbent
  }
}

}  // namespace
}  // namespace segue
