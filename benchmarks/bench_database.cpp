// Motion database build, end to end (not a timed test: figures to read and compare).
//
// (i)   the shared Bandai Namco locomotion (dataset 2: 86 clips, 13,037 frames at 30 fps),
//       retargeted onto the canonical humanoid, built with default parameters;
// (ii)  one hour of 30 fps motion (108,000 frames) made from those clips: mirrored (left and right
//       swapped, x -> -x) and time-warped (0.75x to 1.25x speed) copies, written as BVH on the
//       canonical skeleton and built with --no-retarget;
// (ii-b) the hour with the three rules that set the bound's thresholds relaxed (16 candidates a
//       frame, none below the threshold, no connect rule): how much those rules cost the bound;
//       SEGUE_BENCH_NO_RULES=1 leaves it out;
// (i-c), (ii-c), (iv-c) the same sets with transitions at contact changes only
//       (--transitions-at contact_changes): the speed-up against every frame, and a bounded scan
//       of it against its full scan;
// (iii) the hour with --mirror (two hours);
// (iv)  with SEGUE_BENCH_BIG=1: five hours (540,000 frames, made the same way; the hour is its
//       first 108,000), and four hours of it built, then the fifth hour added
//       (SEGUE_BENCH_BIG_CC_ONLY=1: only (iv-c), without the every-frame five hours).
// For each: wall time per stage, pairs per second, what the bounded scan skipped (per checkpoint
// of the partial-distance bound) and evaluated, peak resident memory (VmHWM after resetting it
// through /proc/self/clear_refs) and per frame. (i) and (ii) are built again with --full-scan in
// the same run: the speed-up, and whether every table is the same (hashed). In the same run, the
// plain double reference (frame_distance_reference) is timed on a 600 x 600 subset of (i)'s
// frames and the raw kernel on all of (i)'s pairs.
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <mutex>
#include <thread>
#include <vector>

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
// Multiply-add chains on vectors of LANES floats, 16 independent chains per thread so the
// latency is hidden.
#define SEGUE_CHAINS(NAME, LANES, ATTR)                                     \
  ATTR float NAME(long long steps) {                                        \
    typedef float V __attribute__((vector_size(LANES * 4)));                \
    const V zero = {};                                                      \
    const V m = zero + 0.999999f, c = zero + 1e-7f;                         \
    V acc[16];                                                              \
    for (int k = 0; k < 16; ++k) acc[k] = zero + static_cast<float>(k + 1); \
    for (long long i = 0; i < steps; ++i)                                   \
      for (int k = 0; k < 16; ++k) acc[k] = acc[k] * m + c;                 \
    float x = 0;                                                            \
    for (int k = 0; k < 16; ++k)                                            \
      for (int l = 0; l < LANES; ++l) x += acc[k][l];                       \
    return x;                                                               \
  }
SEGUE_CHAINS(chains4, 4, )
#if defined(__x86_64__)
SEGUE_CHAINS(chains16, 16, __attribute__((target("avx512f,fma"))))
SEGUE_CHAINS(chains8, 8, __attribute__((target("avx2,fma"))))
#endif
#undef SEGUE_CHAINS

// This machine's floating-point bound, measured: the widest vectors the distance kernel's
// dispatch would pick here (AVX-512, AVX2 or 4 lanes; graph/distance.h), with fused multiply-adds
// where the machine has them, on every hardware thread. Returns flops per second and the lanes.
std::pair<double, int> flop_bound() {
  const int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const long long steps = 20'000'000;
  int lanes = 4;
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx512f")) {
    lanes = 16;
  } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    lanes = 8;
  }
#endif
  std::vector<float> sink(static_cast<std::size_t>(threads));
  const auto t = Clock::now();
  parallel_for(0, threads, 1, threads, [&](long long t0, long long t1) {
    for (long long th = t0; th < t1; ++th) {
#if defined(__x86_64__)
      sink[static_cast<std::size_t>(th)] = lanes == 16 ? chains16(steps) : lanes == 8 ? chains8(steps) : chains4(steps);
#else
      sink[static_cast<std::size_t>(th)] = chains4(steps);
#endif
    }
  });
  const double secs = since(t);
  float x = 0;
  for (const float v : sink) x += v;
  if (x == 12345.0f) std::printf(" ");  // keeps the loop
  return {2.0 * lanes * 16 * static_cast<double>(steps) * threads / secs, lanes};
}

double peak_mib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

// The connect rule's state (ScanWork::connect_bytes, measured) and its projection to forty hours
// (clips grow with the hours: this set's clips per hour). Two parts (graph/clip_pair_bests.h): the
// nearest-clip lists, at most 2 x kKeep 16-byte entries per clip and thread, with the limits and
// the descents' heaps: linear in the clips; and the groups, one copy shared by the threads, per clip and group of kGroup clips two
// 12-byte candidates and two 4-byte thresholds (and 4,096 lock stripes): clips^2 / kGroup. The lists part is projected from its measured bytes a
// clip, the groups part exactly. Beside it, the layout before it: every ordered pair of clips'
// best (12 bytes) in each thread's scan and in the merged one, and per pair a cut, a best cut and
// a threshold (4 bytes each).
void connect_state(const ScanWork& w, double hours) {
  if (w.clips == 0) return;
  const double mib = 1048576.0, c = w.clips;
  const int threads = worker_threads(0);
  const auto groups = [&](double clips) { return clips * std::ceil(clips / ClipPairBests::kGroup) * (2.0 * 12 + 2.0 * 4) + 4096.0 * sizeof(std::mutex); };
  const auto dense = [&](double clips) { return clips * clips * (12.0 * (threads + 1) + 12.0); };
  const double lists = static_cast<double>(w.connect_bytes) - groups(c);
  std::printf(
      "  connect rule's state: %.2f MiB for %d clips (nearest-clip lists %.2f MiB, groups %.2f MiB; %d threads); the per-pair layout before it: %.1f MiB\n",
      static_cast<double>(w.connect_bytes) / mib, w.clips, lists / mib, groups(c) / mib, threads, dense(c) / mib);
  if (hours <= 0) return;
  const double c40 = c * 40 / hours;
  std::printf("  projected at forty hours (%.0f clips): %.0f MiB (lists %.0f, groups %.0f), against %.1f GiB in the per-pair layout\n", c40,
              (lists * c40 / c + groups(c40)) / mib, lists * c40 / c / mib, groups(c40) / mib, dense(c40) / (1024 * mib));
}

void report(const char* what, const DatabaseInfo& i, double peak, double hours = 0) {
  std::printf(
      "%s: %zu clips, %d frames, %lld pairs in %.2f s (%.1f million pairs/s over the scan); total %.2f s (load %.2f, features and clusters %.2f, prune %.2f, "
      "write %.2f)\n",
      what, i.clips.size(), i.frames, i.counts.pairs, i.times.pairs, static_cast<double>(i.counts.pairs) / i.times.pairs / 1e6, i.times.total, i.times.load,
      i.times.features, i.times.prune, i.times.write);
  std::printf("  peak memory %.0f MiB (%.0f bytes per frame); %lld transitions (%.1f per frame), %.1f%% of frames in the largest SCC, sigma %.3g\n", peak,
              peak * 1048576.0 / i.frames, i.transitions, static_cast<double>(i.transitions) / i.frames, 100.0 * i.frames_in_largest / i.frames, i.sigma);
  const ScanWork& w = i.work;
  if (w.pairs == 0) return;
  const double all = static_cast<double>(w.pairs);
  long long stopped = 0;
  std::printf("  scan: %lld pairs in tiles (each unordered pair once, with halos); skipped by the bound at checkpoints", w.pairs);
  for (int s = 0; s < DistanceKernel::kStages; ++s) {
    stopped += w.stopped[s];
    std::printf(" %.1f%%", 100.0 * static_cast<double>(w.stopped[s]) / all);
  }
  std::printf(" (%.1f%% in all), evaluated in full %.1f%%; work %.1f%% of a full scan; clip pairs' first candidates %.2f s",
              100.0 * static_cast<double>(stopped) / all, 100.0 * static_cast<double>(w.stopped[DistanceKernel::kStages]) / all, 100.0 * w.work / all,
              w.seed_seconds);
  if (w.old_pairs) std::printf("; %lld stored pairs not rescanned", w.old_pairs);
  std::printf("\n");
  connect_state(w, hours);
}

// Every table of a database, hashed row by row (primary-key order): equal files hash equal.
std::string tables_hash(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return "?";
  std::vector<std::string> names;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name", -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW) names.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over types and bytes
  const auto mix = [&h](const void* p, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) h = (h ^ static_cast<const unsigned char*>(p)[k]) * 1099511628211ull;
  };
  for (const auto& t : names) {
    mix(t.data(), t.size());
    sqlite3_prepare_v2(db, ("SELECT * FROM " + t + " ORDER BY 1, 2").c_str(), -1, &st, nullptr);
    while (sqlite3_step(st) == SQLITE_ROW)
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const int type = sqlite3_column_type(st, c);
        mix(&type, sizeof type);
        if (const void* b = sqlite3_column_blob(st, c)) mix(b, static_cast<std::size_t>(sqlite3_column_bytes(st, c)));
      }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  char out[32];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

// Builds `inputs` again with --full-scan and prints the speed-up and whether the files agree.
bool compare_full_scan(const char* what, const std::string& db, const std::vector<std::string>& inputs, DatabaseOptions o, const DatabaseInfo& bounded) {
  if (std::getenv("SEGUE_BENCH_NO_FULL")) return true;
  o.full_scan = true;
  const std::string full = db + ".full";
  reset_peak();
  auto f = build_database(full, inputs, o);
  if (!f) return std::fprintf(stderr, "%s\n", f.error().to_string().c_str()), false;
  const std::string a = tables_hash(db), b = tables_hash(full);
  std::printf("  %s with --full-scan: scan %.2f s, total %.2f s (peak %.0f MiB); bounded scan %.2fx faster, whole build %.2fx; tables %s (%s %s)\n", what,
              f->times.pairs, f->times.total, peak_mib(), f->times.pairs / bounded.times.pairs, f->times.total / bounded.times.total,
              a == b ? "identical" : "DIFFERENT", a.c_str(), b.c_str());
  return a == b;
}

// A build with transitions at contact changes (graph/transitions.h) beside the every-frame build
// `every` of the same inputs: its figures, the speed-up, and a bounded scan of it (bounds at any
// size) against its full scan, table for table.
bool contact_changes_row(const char* label, const char* what, const fs::path& db, const std::vector<std::string>& inputs, DatabaseOptions o,
                         const DatabaseInfo* every) {
  o.transitions.frames = TransitionFrames::ContactChanges;
  reset_peak();
  auto c = build_database(db.string(), inputs, o);
  const double peak = peak_mib();
  if (!c) return std::fprintf(stderr, "%s\n", c.error().to_string().c_str()), false;
  report(label, *c, peak);
  if (every)
    std::printf(
        "  %.2fx faster than every frame's build (%.2f s against %.2f s; scan %.2f s against %.2f s): %lld pairs against %lld (%.1f%%), %lld transitions "
        "against %lld, "
        "%.1f%% of the frames in the largest component against %.1f%%\n",
        every->times.total / c->times.total, c->times.total, every->times.total, c->times.pairs, every->times.pairs, c->counts.pairs, every->counts.pairs,
        100.0 * static_cast<double>(c->counts.pairs) / static_cast<double>(every->counts.pairs), c->transitions, every->transitions,
        100.0 * c->frames_in_largest / c->frames, 100.0 * every->frames_in_largest / every->frames);
  if (std::getenv("SEGUE_BENCH_NO_FULL")) return true;
  o.bounded_scan = true;
  const fs::path bounded = db.string() + ".bounded";
  auto b = build_database(bounded.string(), inputs, o);
  if (!b) return std::fprintf(stderr, "%s\n", b.error().to_string().c_str()), false;
  std::printf("  %s bounded (at any size): scan %.2f s, %.1f%% of a full scan's work\n", what, b->times.pairs,
              100.0 * b->work.work / static_cast<double>(std::max(1LL, b->work.pairs)));
  return compare_full_scan(what, bounded.string(), inputs, o, *b);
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
  bool identical = compare_full_scan("bandai", (tmp / "bandai.db").string(), files, {}, *bandai);
  // (i-c) Transitions at contact changes only.
  identical =
      contact_changes_row("(i-c) bandai, transitions at contact changes", "bandai at contact changes", tmp / "bandai_cc.db", files, {}, &*bandai) && identical;
  {
    // (i-b) The same with --mirror: twice the frames, four times the pairs.
    DatabaseOptions m;
    m.mirror = true;
    reset_peak();
    auto mb = build_database((tmp / "bandai_mirror.db").string(), files, m);
    const double peak = peak_mib();
    if (!mb) return std::fprintf(stderr, "%s\n", mb.error().to_string().c_str()), 1;
    report("(i-b) bandai --mirror", *mb, peak);
    std::printf("  --mirror costs %.2fx the build time of (i) (%.2f s against %.2f s) for 2x the frames and %.1fx the pairs\n",
                mb->times.total / bandai->times.total, mb->times.total, bandai->times.total,
                static_cast<double>(mb->counts.pairs) / static_cast<double>(bandai->counts.pairs));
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
  double ref_rate = 0, kernel_rate = 0, flops = 0;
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
    // Floating-point operations a pair, counted from the kernel's units (graph/distance.cpp's
    // eval; a multiply-add 2, a compare none): a rotation (4 values) 4 differences, 7 for the
    // squared chord, 1 for its complement, 1 weight, 14 for the degree-6 polynomial and 2 to
    // accumulate, 29 in all; any other value a difference and a multiply-add, 3.
    for (const DistanceKernel::Unit& u : k.units()) flops += u.kind == 4 ? 29.0 : 3.0 * u.kind;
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
        mins[b] = best;
      }
    });
    kernel_rate = static_cast<double>(n) * n / since(t);
    std::printf("raw kernel (all cores, no scan): %.0f million pairs/s = %.0f GFLOP/s at %.0f flops per pair (counted from the kernel's %zu units)\n",
                kernel_rate / 1e6, kernel_rate * flops / 1e9, flops, k.units().size());
  }
  const double bandai_rate = static_cast<double>(bandai->counts.pairs) / bandai->times.pairs;
  std::printf("speed-up of the build's scan over the reference: %.0fx (raw kernel %.0fx)\n", bandai_rate / ref_rate, kernel_rate / ref_rate);
  {
    // The scan evaluates each unordered pair once (counts.pairs counts both orders: the tiles'
    // pairs, ScanWork::pairs, are what was evaluated, with halos), the raw kernel every pair.
    const auto [bound, lanes] = flop_bound();
    const double scan_evals = static_cast<double>(bandai->work.pairs) / bandai->times.pairs;
    std::printf(
        "this machine's floating-point bound (%u hardware threads, %d-lane float multiply-adds, 16 chains each, measured): %.1f GFLOP/s;\n"
        "  the build's every-frame scan of (i) evaluates %.0f million pairs/s: %.1f GFLOP/s at %.0f flops each, %.0f%% of the bound; the raw kernel %.0f%%\n",
        std::thread::hardware_concurrency(), lanes, bound / 1e9, scan_evals / 1e6, scan_evals * flops / 1e9, flops, 100 * scan_evals * flops / bound,
        100 * kernel_rate * flops / bound);
  }

  // (ii) One hour: mirrored and time-warped copies. (SEGUE_BENCH_FRAMES=N: N frames instead.)
  // With SEGUE_BENCH_BIG, five hours are written; the hour is their first 108,000 frames.
  const bool big = std::getenv("SEGUE_BENCH_BIG") != nullptr;
  const double speeds[] = {1.0, 0.8, 1.2, 0.9, 1.1, 0.85, 1.15, 0.95, 1.05, 0.75, 1.25, 0.825, 1.175, 0.875, 1.125, 0.925, 1.075, 0.975, 1.025, 0.775, 1.225};
  const int target = big ? 540000 : std::getenv("SEGUE_BENCH_FRAMES") ? std::atoi(std::getenv("SEGUE_BENCH_FRAMES")) : 108000;
  const int hour_frames = std::min(target, 108000);
  std::vector<std::pair<std::string, int>> written;  // file, first frame
  int frames = 0, k = 0;
  for (int pass = 0; frames < target && pass < 42; ++pass) {
    const bool mirror = pass % 2 == 1;
    const double speed = speeds[(pass / 2) % 21];
    for (std::size_t c = 0; c < db->clips.size() && frames < target; ++c) {
      Clip clip = mirror ? mirrored(db->skeleton, db->clips[c]) : db->clips[c];
      if (speed != 1.0) {
        const double ft = clip.frame_time();
        clip = clip_resample(clip, ft * speed);
        clip.set_frame_time(ft);
      }
      // The hour ends exactly at 108,000 frames (its last clip cut), as before; so does the set.
      const int end = frames < hour_frames ? hour_frames : target;
      if (frames + clip.num_frames() > end) clip = clip_slice(clip, 0, end - frames);
      char name[64];
      std::snprintf(name, sizeof name, "c%05d_%s.bvh", k++, db->info.clips[c].c_str());
      const fs::path path = tmp / "hour" / name;
      if (auto s = save_bvh(bvh_from_motion(db->skeleton, clip), path.string()); !s) return std::fprintf(stderr, "%s\n", s.error().to_string().c_str()), 1;
      written.push_back({path.string(), frames});
      frames += clip.num_frames();
    }
  }
  std::vector<std::string> hour_files;
  for (const auto& [f, first] : written)
    if (first < hour_frames) hour_files.push_back(f);
  DatabaseOptions o;
  o.retarget = false;
  reset_peak();
  auto hour = build_database((tmp / "hour.db").string(), hour_files, o);
  const double hour_peak = peak_mib();
  if (!hour) return std::fprintf(stderr, "%s\n", hour.error().to_string().c_str()), 1;
  report("(ii) one hour", *hour, hour_peak, 1.0);
  identical = compare_full_scan("one hour", (tmp / "hour.db").string(), hour_files, o, *hour) && identical;
  const double hour_rate = static_cast<double>(hour->counts.pairs) / hour->times.pairs;
  std::printf("  speed-up of the scan over the reference: %.0fx\n", hour_rate / ref_rate);
  // (ii-c) The hour with transitions at contact changes only: what changing what is searched buys
  // (issue 15's targets are for the whole build).
  identical =
      contact_changes_row("(ii-c) one hour, transitions at contact changes", "the hour at contact changes", tmp / "hour_cc.db", hour_files, o, &*hour) &&
      identical;
  if (!std::getenv("SEGUE_BENCH_NO_RULES")) {
    // (ii-b) What the database's rules cost the bound (issue 15): the hour again with each frame's
    // 16 best kept instead of 64, nothing kept below the threshold for later re-thresholding, and
    // no connect rule (which needs the exact best of every pair of clips). Not a database anyone
    // should want (the connect rule is what keeps kinds of motion joined), but the most these
    // three rules can be holding the partial-distance bound back.
    DatabaseOptions r = o;
    r.transitions.keep_per_frame = 16;
    r.transitions.keep_probability = r.transitions.min_probability;
    r.transitions.connect_clips = false;
    reset_peak();
    auto rh = build_database((tmp / "hour_rules.db").string(), hour_files, r);
    const double peak = peak_mib();
    if (!rh) return std::fprintf(stderr, "%s\n", rh.error().to_string().c_str()), 1;
    report("(ii-b) one hour, keep_per_frame 16, keep = threshold, no connect", *rh, peak);
    std::printf("  the three rules cost the bound %.2fx the scan (%.1f s against %.1f s), %.2fx its work\n", hour->times.pairs / rh->times.pairs,
                hour->times.pairs, rh->times.pairs, hour->work.work / rh->work.work);
  }
  if (!std::getenv("SEGUE_BENCH_NO_HOUR_MIRROR")) {
    // (iii) The hour with --mirror: two hours of motion.
    DatabaseOptions m = o;
    m.mirror = true;
    reset_peak();
    auto mh = build_database((tmp / "hour_mirror.db").string(), hour_files, m);
    const double peak = peak_mib();
    if (!mh) return std::fprintf(stderr, "%s\n", mh.error().to_string().c_str()), 1;
    report("(iii) one hour --mirror", *mh, peak);
    std::printf("  --mirror costs %.2fx the build time of (ii) (%.1f s against %.1f s)\n", mh->times.total / hour->times.total, mh->times.total,
                hour->times.total);
  }
  if (big) {
    // (iv) Five hours; with SEGUE_BENCH_BIG=2 also four of them, then the fifth added (a build of
    // the five is the reference).
    std::vector<std::string> all, four, fifth;
    for (const auto& [f, first] : written) {
      all.push_back(f);
      (first < 432000 ? four : fifth).push_back(f);
    }
    // (iv-c) Five hours at contact changes (SEGUE_BENCH_BIG_CC_ONLY: only this, not the every-frame
    // build of (iv), which takes ten minutes or more).
    identical =
        contact_changes_row("(iv-c) five hours, transitions at contact changes", "five hours at contact changes", tmp / "five_cc.db", all, o, nullptr) &&
        identical;
    if (std::getenv("SEGUE_BENCH_BIG_CC_ONLY")) {
      std::printf("every bounded scan wrote the full scan's database: %s\n", identical ? "yes" : "NO");
      if (!std::getenv("SEGUE_BENCH_KEEP")) fs::remove_all(tmp);
      return identical ? 0 : 1;
    }
    reset_peak();
    auto five = build_database((tmp / "five.db").string(), all, o);
    const double five_peak = peak_mib();
    if (!five) return std::fprintf(stderr, "%s\n", five.error().to_string().c_str()), 1;
    report("(iv) five hours", *five, five_peak, 5.0);
    // Per work item (a pair of 256-frame blocks), for projections: the scan's wall time over items.
    const double blocks = std::ceil(five->frames / 256.0), items = blocks * (blocks + 1) / 2;
    std::printf("  %.0f work items, %.2f ms each on average (scan wall time x 2 cores / items)\n", items, five->times.pairs * 2 * 1000 / items);
    if (std::string(std::getenv("SEGUE_BENCH_BIG")) != "2") {
      std::printf("every bounded scan wrote the full scan's database: %s\n", identical ? "yes" : "NO");
      if (!std::getenv("SEGUE_BENCH_KEEP")) fs::remove_all(tmp);
      return identical ? 0 : 1;
    }
    reset_peak();
    auto f4 = build_database((tmp / "four.db").string(), four, o);
    if (!f4) return std::fprintf(stderr, "%s\n", f4.error().to_string().c_str()), 1;
    report("(iv-a) four hours", *f4, peak_mib());
    reset_peak();
    auto added = add_to_database((tmp / "four.db").string(), fifth, o);
    if (!added) return std::fprintf(stderr, "%s\n", added.error().to_string().c_str()), 1;
    report("(iv-b) four hours + add of the fifth", *added, peak_mib());
    const std::string a = tables_hash((tmp / "four.db").string()), b = tables_hash((tmp / "five.db").string());
    std::printf("  add of the fifth hour: %.1f s against %.1f s for the five-hour build; tables %s the five-hour build's (%s %s)\n", added->times.total,
                five->times.total, a == b ? "identical to" : "DIFFERENT from", a.c_str(), b.c_str());
    identical = identical && a == b;
  }
  std::printf("every bounded scan wrote the full scan's database: %s\n", identical ? "yes" : "NO");
  if (!std::getenv("SEGUE_BENCH_KEEP")) fs::remove_all(tmp);
  return identical ? 0 : 1;
}
