// Frame-distance throughput (pairs per second) for the motion database.
//
// Method: the 86 Bandai Namco dataset-2 clips (13,037 frames at 30 fps, one 22-joint skeleton),
// features computed once (not timed). "reference": frame_distance_reference in double, one
// thread, over a 500 x 500 block of frames spread over the set. "kernel": DistanceKernel over
// all N x N pairs in 64 x 2048 tiles, rows split over all cores (parallel_for), each tile
// reduced to its minimum so no N x N matrix exists. The ratio is printed at the end.
// "cluster_poses": the database's pose clustering of the same frames, on one thread and on all.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "segue/base/parallel.h"
#include "segue/graph/clusters.h"
#include "segue/graph/distance.h"
#include "segue/io/load.h"

namespace fs = std::filesystem;

namespace {
struct Data {
  std::vector<segue::LoadedMotion> clips;
  segue::FrameFeatures features;
};
Data* data() {
  static Data* d = [] {
    auto* x = new Data;
    const fs::path dir = fs::path(SEGUE_SHARED_DATA) / "bandai-namco";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return static_cast<Data*>(nullptr);
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().rfind("dataset-2_", 0) == 0) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) x->clips.push_back(std::move(segue::load_motion(f)).value());
    std::vector<const segue::Clip*> ptrs;
    for (const auto& c : x->clips) ptrs.push_back(&c.motion.clip);
    x->features = segue::compute_features(x->clips[0].motion.skeleton, ptrs);
    return x;
  }();
  return d;
}

void bm_reference(benchmark::State& st) {
  Data* d = data();
  if (!d) return st.SkipWithError("shared data absent");
  const int n = d->features.num_frames, m = 500, step = n / m;
  double sum = 0;
  for (auto _ : st)
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) sum += segue::frame_distance_reference(d->features, a * step, b * step);
  benchmark::DoNotOptimize(sum);
  st.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(m) * m * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}

void bm_kernel_all_pairs(benchmark::State& st) {
  Data* d = data();
  if (!d) return st.SkipWithError("shared data absent");
  const segue::DistanceKernel k(d->features);
  const int n = k.num_frames();
  constexpr int kRows = 64, kCols = 2048;
  for (auto _ : st) {
    std::vector<float> mins(static_cast<std::size_t>((n + kRows - 1) / kRows), 0.0f);
    segue::parallel_for(0, (n + kRows - 1) / kRows, 1, 0, [&](long long b0, long long b1) {
      std::vector<float> tile(static_cast<std::size_t>(kRows) * kCols);
      for (long long b = b0; b < b1; ++b) {
        const int i0 = static_cast<int>(b) * kRows, i1 = std::min(n, i0 + kRows);
        float best = 1e30f;
        for (int t0 = 0; t0 < k.num_tiles(); t0 += kCols / 16) {
          const int t1 = std::min(k.num_tiles(), t0 + kCols / 16);
          k.tiles(i0, i1, t0, t1, tile.data(), kCols);
          for (int r = 0; r < i1 - i0; ++r)
            for (int j = 0; j < std::min(kCols, n - t0 * 16); ++j)
              best = std::min(best, tile[static_cast<std::size_t>(r) * kCols + static_cast<std::size_t>(j)]);
        }
        mins[b] = best;
      }
    });
    benchmark::DoNotOptimize(mins);
  }
  const double pairs = static_cast<double>(n) * n;
  st.counters["pairs_per_s"] = benchmark::Counter(pairs * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["frames"] = n;
}
// Lee's pose clusters over the same frames (graph/clusters.h: k-means++ and Lloyd, the count the
// database picks, 20 here), on st.range(0) threads (0: all cores).
void bm_cluster_poses(benchmark::State& st) {
  Data* d = data();
  if (!d) return st.SkipWithError("shared data absent");
  segue::ClusterOptions o;
  o.threads = static_cast<int>(st.range(0));
  int iterations = 0;
  for (auto _ : st) {
    const segue::PoseClusters c = segue::cluster_poses(d->features, o);
    iterations = c.iterations;
    benchmark::DoNotOptimize(c.of.data());
  }
  st.counters["frames"] = d->features.num_frames;
  st.counters["lloyd_iterations"] = iterations;
}
}  // namespace

BENCHMARK(bm_cluster_poses)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(bm_reference)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(bm_kernel_all_pairs)->Unit(benchmark::kMillisecond)->MinTime(2.0);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
