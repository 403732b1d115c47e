#include "mpi_scan.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#ifdef SEGUE_WITH_MPI
#include <mpi.h>
#endif

namespace segue::cli {

#ifdef SEGUE_WITH_MPI
namespace {
class MpiScan final : public DistributedScan {
 public:
  MpiScan() {
    int ready = 0;
    MPI_Initialized(&ready);
    if (!ready) MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiScan() override { MPI_Finalize(); }
  bool is_root() const override { return rank_ == 0; }
  float share(float value) override {
    MPI_Bcast(&value, 1, MPI_FLOAT, 0, MPI_COMM_WORLD);
    return value;
  }
  // Items go to ranks by estimated work (PairScan::estimate_work, each rank estimating every
  // size-th item, shared with Allgatherv), largest first to the least loaded rank: every rank
  // computes the same assignment. The root prints each rank's work and idle time.
  // Long: estimate, assign, scan and gather are the four collective steps every rank takes in the
  // same order; keeping them in one function keeps the MPI calls visibly matched.
  CandidateScan scan(const PairScan& scan, int first_new, std::span<const Candidate> seed) override {
    const int items = scan.num_blocks();
    std::vector<int> probe;
    for (int k = rank_; k < items; k += size_) probe.push_back(k);
    const double t_est = MPI_Wtime();
    std::vector<double> est = scan.estimate_work(probe);
    for (std::size_t q = 0; q < probe.size(); ++q)
      if ((scan.item(probe[q]).second + 1) * PairScan::kBlock <= first_new) est[q] = 0;  // old x old (add): not scanned
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    for (int r = 0, at = 0; r < size_; ++r) {
      counts[r] = (items - r + size_ - 1) / size_;
      displs[r] = at;
      at += counts[r];
    }
    std::vector<double> all(static_cast<std::size_t>(items));
    MPI_Allgatherv(est.data(), static_cast<int>(est.size()), MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    const double est_seconds = MPI_Wtime() - t_est;
    const auto estimate = [&](int k) { return all[displs[static_cast<std::size_t>(k % size_)] + k / size_]; };
    std::vector<int> by_work(static_cast<std::size_t>(items));
    for (int k = 0; k < items; ++k) by_work[k] = k;
    std::stable_sort(by_work.begin(), by_work.end(), [&](int a, int b) { return estimate(a) > estimate(b); });
    std::vector<double> load(static_cast<std::size_t>(size_), 0.0);
    std::vector<int> mine;
    for (int k : by_work) {
      const auto least = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
      load[least] += estimate(k);
      if (least == rank_) mine.push_back(k);
    }
    std::sort(mine.begin(), mine.end());
    const double t_scan = MPI_Wtime();
    CandidateScan s = scan.run(mine, first_new, seed);
    const double scan_seconds = MPI_Wtime() - t_scan;
    // Per rank: items, estimated work, work done, scan seconds, estimate seconds.
    const double mine_stats[5] = {static_cast<double>(mine.size()), load[rank_], s.work.work, scan_seconds, est_seconds};
    std::vector<double> stats(static_cast<std::size_t>(size_) * 5);
    MPI_Gather(mine_stats, 5, MPI_DOUBLE, stats.data(), 5, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (rank_ == 0) {
      double longest = 0;
      for (int r = 0; r < size_; ++r) longest = std::max(longest, stats[static_cast<std::size_t>(r) * 5 + 3]);
      std::printf("MPI: %d ranks, items split by estimated work (estimates took %.2f s):\n", size_, est_seconds);
      for (int r = 0; r < size_; ++r) {
        const double* x = stats.data() + static_cast<std::size_t>(r) * 5;
        std::printf("  rank %d: %.0f items, estimated %.3g pairs' worth, evaluated %.3g, scan %.2f s, idle %.2f s\n", r, x[0], x[1], x[2], x[3],
                    longest - x[3]);
      }
    }
    // Message: 3 counts, histogram length, clip count, clip-pair entry count, histogram, the
    // connect lists' entries (ClipPairBests::entries, rebuilt on the root: exact, as any split
    // merges to the whole), candidates (12 bytes each).
    const auto hist = s.histogram.to_sparse();
    const std::vector<Candidate> pairs = s.pair_best.entries();
    const std::size_t hist_bytes = hist.size() * sizeof(std::uint64_t), min_bytes = pairs.size() * sizeof(Candidate);
    const long long head[6] = {s.pairs, s.local_minima, s.after_contacts, static_cast<long long>(hist.size()), s.clips, static_cast<long long>(pairs.size())};
    std::vector<char> msg(sizeof head + hist_bytes + min_bytes + s.candidates.size() * sizeof(Candidate));
    std::memcpy(msg.data(), head, sizeof head);
    if (hist_bytes) std::memcpy(msg.data() + sizeof head, hist.data(), hist_bytes);
    if (min_bytes) std::memcpy(msg.data() + sizeof head + hist_bytes, pairs.data(), min_bytes);
    if (!s.candidates.empty()) std::memcpy(msg.data() + sizeof head + hist_bytes + min_bytes, s.candidates.data(), s.candidates.size() * sizeof(Candidate));
    // Sizes first (as long long: a rank's share may pass 2 GiB on big sets), then the bytes in
    // chunks MPI's int counts can carry.
    long long bytes = static_cast<long long>(msg.size());
    std::vector<long long> sizes(static_cast<std::size_t>(size_));
    MPI_Gather(&bytes, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    constexpr long long kChunk = 1 << 30;
    if (rank_ != 0) {
      for (long long off = 0; off < bytes; off += kChunk)
        MPI_Send(msg.data() + off, static_cast<int>(std::min(kChunk, bytes - off)), MPI_BYTE, 0, 7, MPI_COMM_WORLD);
      return {};
    }
    for (int r = 1; r < size_; ++r) {
      std::vector<char> in(static_cast<std::size_t>(sizes[r]));
      const auto n = static_cast<long long>(in.size());
      for (long long off = 0; off < n; off += kChunk)
        MPI_Recv(in.data() + off, static_cast<int>(std::min(kChunk, n - off)), MPI_BYTE, r, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      CandidateScan o;
      long long h[6];
      std::memcpy(h, in.data(), sizeof h);
      o.pairs = h[0];
      o.local_minima = h[1];
      o.after_contacts = h[2];
      std::vector<std::uint64_t> sparse(static_cast<std::size_t>(h[3]));
      if (!sparse.empty()) std::memcpy(sparse.data(), in.data() + sizeof h, sparse.size() * sizeof(std::uint64_t));
      o.histogram = DistanceHistogram::from_sparse(sparse);
      o.clips = static_cast<int>(h[4]);
      std::vector<Candidate> best(static_cast<std::size_t>(h[5]));
      std::size_t at = sizeof h + sparse.size() * sizeof(std::uint64_t);
      if (!best.empty()) std::memcpy(best.data(), in.data() + at, best.size() * sizeof(Candidate));
      at += best.size() * sizeof(Candidate);
      o.pair_best.assign(o.clips, best, [&](int frame) { return scan.clip_of(frame); });
      o.candidates.resize((in.size() - at) / sizeof(Candidate));
      if (!o.candidates.empty()) std::memcpy(o.candidates.data(), in.data() + at, o.candidates.size() * sizeof(Candidate));
      s.merge(std::move(o));
    }
    return s;
  }

 private:
  int rank_ = 0, size_ = 1;
};
}  // namespace

std::unique_ptr<DistributedScan> make_mpi_scan() { return std::make_unique<MpiScan>(); }
#else
std::unique_ptr<DistributedScan> make_mpi_scan() {
  std::fprintf(stderr, "segue: this segue was built without MPI (install libopenmpi-dev and reconfigure)\n");
  return nullptr;
}
#endif

}  // namespace segue::cli
