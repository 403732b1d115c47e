// Motion database build, end to end (not a timed test: figures to read and compare).
//
// (i)  the shared Bandai Namco locomotion (dataset 2: 86 clips, 13,037 frames at 30 fps),
//      retargeted onto the canonical humanoid, built with default parameters;
// (ii) one hour of 30 fps motion (108,000 frames) made from those clips: mirrored (left and right
//      swapped, x -> -x) and time-warped (0.8x to 1.2x speed) copies, written as BVH on the
//      canonical skeleton and built with --no-retarget.
// For each: wall time per stage, pair distances per second over the whole scan, peak resident
// memory of the build (VmHWM after resetting it through /proc/self/clear_refs), transitions and
// the share of frames in the largest strongly connected component. In the same run, the plain
// double reference (frame_distance_reference) is timed on a 600 x 600 subset of (i)'s frames and
// the raw kernel on all of (i)'s pairs; the speed-ups are printed.
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench_util.h"
#include "segue/base/allocator.h"
#include "segue/base/parallel.h"
#include "segue/clip/edit.h"
#include "segue/database/database.h"
#include "segue/retarget/mirror.h"
#include "segue/graph/distance.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"

namespace fs = std::filesystem;
using namespace segue;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void reset_peak() { std::ofstream("/proc/self/clear_refs") << "5"; }
double peak_mib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

void report(const char* what, const DatabaseInfo& i, double peak) {
  std::printf("%s: %zu clips, %d frames, %lld pairs in %.2f s (%.1f million pairs/s over the scan); total %.2f s (load %.2f, features and clusters %.2f, prune %.2f, write %.2f)\n",
              what, i.clips.size(), i.frames, i.counts.pairs, i.times.pairs, static_cast<double>(i.counts.pairs) / i.times.pairs / 1e6, i.times.total, i.times.load,
              i.times.features, i.times.prune, i.times.write);
  std::printf("  peak memory %.0f MiB; %lld transitions (%.1f per frame), %.1f%% of frames in the largest SCC, sigma %.3g\n", peak, i.transitions,
              static_cast<double>(i.transitions) / i.frames, 100.0 * i.frames_in_largest / i.frames, i.sigma);
}

int type_of(const std::string& n) {
  return n.find("turn-left") != std::string::npos ? 2 : n.find("turn-right") != std::string::npos ? 3 : n.find("run") != std::string::npos ? 1 : 0;
}

Clip mirrored(const Skeleton& s, const Clip& c) {
  static const MirrorMap map = std::move(mirror_map(s)).value();
  return mirror_clip(c, map);
}
}  // namespace

int main() {
  keep_freed_memory();  // as the CLI does (base/allocator.h): builds here are the CLI's builds
  const std::vector<std::string> files = bench::bandai_dataset2(SEGUE_SHARED_DATA);
  if (files.empty()) {
    std::printf("shared data absent (%s/bandai-namco): nothing to measure\n", SEGUE_SHARED_DATA);
    return 0;
  }
  const fs::path tmp = fs::temp_directory_path() / "segue_bench_database";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "hour");

  // (i) Bandai.
  reset_peak();
  auto bandai = build_database((tmp / "bandai.db").string(), files);
  const double bandai_peak = peak_mib();
  if (!bandai) return std::fprintf(stderr, "%s\n", bandai.error().to_string().c_str()), 1;
  report("(i) bandai", *bandai, bandai_peak);
  {
    // (i-b) The same with --mirror: twice the frames, four times the pairs.
    DatabaseOptions m;
    m.mirror = true;
    reset_peak();
    auto mb = build_database((tmp / "bandai_mirror.db").string(), files, m);
    const double peak = peak_mib();
    if (!mb) return std::fprintf(stderr, "%s\n", mb.error().to_string().c_str()), 1;
    report("(i-b) bandai --mirror", *mb, peak);
    std::printf("  --mirror costs %.2fx the build time of (i) (%.2f s against %.2f s) for 2x the frames and %.1fx the pairs\n", mb->times.total / bandai->times.total,
                mb->times.total, bandai->times.total, static_cast<double>(mb->counts.pairs) / static_cast<double>(bandai->counts.pairs));
  }
  {
    auto m = transition_matrix((tmp / "bandai.db").string());
    long long tm[4][4] = {};
    const std::size_t C = bandai->clips.size();
    for (std::size_t a = 0; a < C; ++a)
      for (std::size_t b = 0; b < C; ++b) tm[type_of(bandai->clips[a])][type_of(bandai->clips[b])] += (*m)[a * C + b];
    const char* names[4] = {"walk", "run", "turn-left", "turn-right"};
    std::printf("  clip types, transitions from (row) to (column):\n  %-11s %8s %8s %10s %10s\n", "", names[0], names[1], names[2], names[3]);
    for (int a = 0; a < 4; ++a) std::printf("  %-11s %8lld %8lld %10lld %10lld\n", names[a], tm[a][0], tm[a][1], tm[a][2], tm[a][3]);
  }

  // Reference and raw kernel on (i)'s frames.
  auto db = load_database((tmp / "bandai.db").string());
  if (!db) return std::fprintf(stderr, "%s\n", db.error().to_string().c_str()), 1;
  std::vector<const Clip*> ptrs;
  for (const auto& c : db->clips) ptrs.push_back(&c);
  FeatureWeights w;
  w.length_unit = 0.017;  // any: speed does not depend on it
  const FrameFeatures F = compute_features(db->skeleton, ptrs, w);
  double ref_rate = 0, kernel_rate = 0;
  {
    const int n = F.num_frames, m = 600, step = n / m;
    double sum = 0;
    const auto t = Clock::now();
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) sum += frame_distance_reference(F, a * step, b * step);
    ref_rate = m * m / since(t);
    std::printf("reference (plain double, one thread): %.2f million pairs/s (checksum %.3g)\n", ref_rate / 1e6, sum);
  }
  {
    const DistanceKernel k(F);
    const int n = k.num_frames(), tiles = k.num_tiles();
    const auto t = Clock::now();
    std::vector<float> mins(static_cast<std::size_t>((n + 63) / 64));
    parallel_for(0, (n + 63) / 64, 1, 0, [&](long long b0, long long b1) {
      std::vector<float> tile(64 * 2048);
      for (long long b = b0; b < b1; ++b) {
        const int i0 = static_cast<int>(b) * 64, i1 = std::min(n, i0 + 64);
        float best = 3e38f;
        for (int t0 = 0; t0 < tiles; t0 += 128) {
          k.tiles(i0, i1, t0, std::min(tiles, t0 + 128), tile.data(), 2048);
          best = std::min(best, tile[0]);
        }
        mins[static_cast<std::size_t>(b)] = best;
      }
    });
    kernel_rate = static_cast<double>(n) * n / since(t);
    std::printf("raw kernel (all cores, no scan): %.0f million pairs/s = %.0f GFLOP/s at 826 flops per pair (22 joints)\n", kernel_rate / 1e6, kernel_rate * 826 / 1e9);
  }
  const double bandai_rate = static_cast<double>(bandai->counts.pairs) / bandai->times.pairs;
  std::printf("speed-up of the build's scan over the reference: %.0fx (raw kernel %.0fx)\n", bandai_rate / ref_rate, kernel_rate / ref_rate);

  // (ii) One hour: mirrored and time-warped copies. (SEGUE_BENCH_FRAMES=N: N frames instead.)
  const double speeds[] = {1.0, 0.8, 1.2, 0.9, 1.1};
  const int target = std::getenv("SEGUE_BENCH_FRAMES") ? std::atoi(std::getenv("SEGUE_BENCH_FRAMES")) : 108000;
  int frames = 0, k = 0;
  for (int pass = 0; frames < target && pass < 10; ++pass) {
    const bool mirror = pass % 2 == 1;
    const double speed = speeds[(pass / 2) % 5];
    for (std::size_t c = 0; c < db->clips.size() && frames < target; ++c) {
      Clip clip = mirror ? mirrored(db->skeleton, db->clips[c]) : db->clips[c];
      if (speed != 1.0) {
        const double ft = clip.frame_time();
        clip = clip_resample(clip, ft * speed);
        clip.set_frame_time(ft);
      }
      if (frames + clip.num_frames() > target) clip = clip_slice(clip, 0, target - frames);
      frames += clip.num_frames();
      char name[64];
      std::snprintf(name, sizeof name, "c%04d_%s.bvh", k++, db->info.clips[c].c_str());
      if (auto s = save_bvh(bvh_from_motion(db->skeleton, clip), (tmp / "hour" / name).string()); !s) return std::fprintf(stderr, "%s\n", s.error().to_string().c_str()), 1;
    }
  }
  DatabaseOptions o;
  o.retarget = false;
  reset_peak();
  auto hour = build_database((tmp / "hour.db").string(), {(tmp / "hour").string()}, o);
  const double hour_peak = peak_mib();
  if (!hour) return std::fprintf(stderr, "%s\n", hour.error().to_string().c_str()), 1;
  report("(ii) one hour", *hour, hour_peak);
  const double hour_rate = static_cast<double>(hour->counts.pairs) / hour->times.pairs;
  std::printf("  speed-up of the scan over the reference: %.0fx\n", hour_rate / ref_rate);
  if (!std::getenv("SEGUE_BENCH_NO_HOUR_MIRROR")) {
    // (iii) The hour with --mirror: two hours of motion.
    DatabaseOptions m = o;
    m.mirror = true;
    reset_peak();
    auto mh = build_database((tmp / "hour_mirror.db").string(), {(tmp / "hour").string()}, m);
    const double peak = peak_mib();
    if (!mh) return std::fprintf(stderr, "%s\n", mh.error().to_string().c_str()), 1;
    report("(iii) one hour --mirror", *mh, peak);
    std::printf("  --mirror costs %.2fx the build time of (ii) (%.1f s against %.1f s)\n", mh->times.total / hour->times.total, mh->times.total, hour->times.total);
  }
  if (!std::getenv("SEGUE_BENCH_KEEP")) fs::remove_all(tmp);
  return 0;
}
