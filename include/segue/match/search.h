#pragma once
// Exact nearest-frame search for motion matching: the row whose normalized features are closest
// (squared Euclidean) to a query, among the rows a search may land on, answered exactly as a scan
// of every row would (same row, same cost; tests compare them).
//
// Acceleration: a bounding-box tree over feature space (the allowed rows split at the median of
// their widest value down to leaves of 8), searched best first: down the nearer child to a leaf,
// the farther ones kept in a heap by their box's distance to the query (the squared distance to
// its nearest point: a lower bound of every row inside), then on from the nearest kept, until no
// kept box can beat the best row. The continuing row's cost is the first bound. (Holden's boxes
// over runs of 16 and 64 consecutive frames were tried first: half a second of walking spans a
// whole gait cycle of foot positions, so a fifth of the rows were still tested.) Rows are padded
// to a multiple of 16 floats and compared 16 (AVX-512), 8 (AVX2) or 4 at a time, chosen once per
// process from the CPU; with contraction into FMAs off (CMakeLists.txt), the bound and the row
// cost round alike, so in floating point too a box's bound never exceeds a row inside it and
// skipping is exact.
//
// Memory: rows x padded values x 4 bytes twice (row order, tree order) plus one box pair per
// inner node, ~ rows / 8 x 4 x padded values x 4 bytes: ~300 bytes per row at 27 values (an hour
// at 30 fps: 33 MB).
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace segue {

class MatchIndex {
 public:
  MatchIndex() = default;
  // `normalized`: rows x values floats (FeatureNormalization::apply); `allowed`: per row, whether
  // a search may return it (not blocked: clip ends, excluded frames, outside the tags asked for).
  MatchIndex(std::span<const float> normalized, int values, std::span<const std::uint8_t> allowed);

  struct Match {
    int row = -1;
    float cost = std::numeric_limits<float>::infinity();
  };
  struct Stats {
    long long boxes = 0, rows = 0;  // boxes and rows whose distance was computed
  };
  // The allowed row r outside [skip_first, skip_last] with the least cost(r) + bias, if that is
  // less than `incumbent.cost` (the row playing on and its cost; no row and infinity when it must
  // change); otherwise `incumbent`. Ties go to the lower row. `query`: values() floats.
  Match search(std::span<const float> query, float bias, int skip_first, int skip_last, Match incumbent, Stats* stats = nullptr) const;
  // The same by testing every row (for tests and for checking the acceleration).
  Match brute_force(std::span<const float> query, float bias, int skip_first, int skip_last, Match incumbent) const;
  // The `k` best allowed rows, best first (a full scan: the viewer's candidate list).
  std::vector<Match> best(std::span<const float> query, int k) const;

  float cost(int row, std::span<const float> query) const;  // squared distance
  int rows() const { return rows_; }
  int values() const { return values_; }
  bool allowed(int row) const { return allowed_[row] != 0; }
  std::span<const float> features(int row) const {
    return {data_.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(stride_), static_cast<std::size_t>(values_)};
  }

 private:
  // A bounding-box tree over the allowed rows in feature space (nodes depth first: a node's
  // first child is the next node, its second `right`), with the rows copied in tree order.
  struct Tree {
    std::vector<float> box, pairs, data;                // while building: nodes x (lo, hi); per inner node its children's; rows in tree order
    std::vector<int> right, first, count, pair_at, id;  // per node; id: tree order -> row
  };
  void padded(std::span<const float> query, float* out) const;
  void build_tree(std::vector<int>& ids);

  int rows_ = 0, values_ = 0, stride_ = 0;
  std::vector<float> data_;  // rows x stride, zero padded
  std::vector<std::uint8_t> allowed_;
  Tree tree_;
};

}  // namespace segue
