// Retarget throughput and archive indexing time.
//
// Method:
//  - Retarget: the largest shared file of the 100-joint Character Creator rig (cmu-iclone/001_01.bvh,
//    1,376 frames) onto the canonical humanoid with method align, on one thread, without the
//    fidelity pass (measure = false), feet kept. Frames per second = clip frames / wall time;
//    the clip is already in memory (parsing is measured by segue_bench_parse).
//    Also with the fidelity pass, and method lengths, for comparison.
//  - Archive: indexing the whole shared folder into a fresh catalog (every file read, parsed and
//    mapped), then re-indexing it unchanged (stat only), each in wall seconds.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "segue/archive/catalog.h"
#include "segue/io/load.h"
#include "segue/retarget/retarget.h"

namespace fs = std::filesystem;

namespace {
const std::string kShared = SEGUE_SHARED_DATA;

struct Fixture {
  segue::LoadedMotion lm;
  segue::SkeletonDefinition def;
  segue::JointMap map;
  segue::Skeleton target;
  segue::RetargetPlan plan;
};

Fixture* fixture() {
  static Fixture* f = [] {
    auto* x = new Fixture;
    auto lm = segue::load_motion(kShared + "/cmu-iclone/001_01.bvh");
    auto def = segue::find_definition("humanoid");
    if (!lm || !def) return static_cast<Fixture*>(nullptr);
    x->lm = std::move(lm).value();
    x->def = std::move(def).value();
    x->map = std::move(segue::map_joints(x->lm.motion.skeleton, &x->lm.motion.clip, x->def)).value();
    x->target = x->def.skeleton();
    x->plan = segue::plan_onto_definition(x->def, x->map);
    return x;
  }();
  return f;
}

void bm_retarget(benchmark::State& st, segue::RetargetMethod method, bool measure) {
  Fixture* f = fixture();
  if (!f) {
    st.SkipWithError("shared data absent");
    return;
  }
  segue::RetargetOptions o;
  o.method = method;
  o.measure = measure;
  for (auto _ : st) {
    auto r = segue::retarget(f->lm.motion.skeleton, f->lm.motion.clip, f->target, f->plan, o);
    benchmark::DoNotOptimize(r);
  }
  st.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(f->lm.motion.clip.num_frames()) * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["source_joints"] = f->lm.motion.skeleton.num_joints();
}

void bm_archive(benchmark::State& st, bool incremental) {
  if (!fs::is_directory(kShared)) {
    st.SkipWithError("shared data absent");
    return;
  }
  const std::string cat = (fs::temp_directory_path() / "segue_bench_archive.sqlite").string();
  for (auto _ : st) {
    if (!incremental) {
      st.PauseTiming();
      for (const char* ext : {"", "-wal", "-shm"}) fs::remove(cat + ext);
      st.ResumeTiming();
    }
    auto r = segue::index_archive(kShared, cat);
    if (!r) st.SkipWithError(r.error().to_string().c_str());
    benchmark::DoNotOptimize(r);
  }
}
}  // namespace

BENCHMARK_CAPTURE(bm_retarget, align_100_joints, segue::RetargetMethod::Align, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_retarget, align_with_fidelity, segue::RetargetMethod::Align, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_retarget, lengths_100_joints, segue::RetargetMethod::Lengths, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_archive, index_shared_fresh, false)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(bm_archive, index_shared_unchanged, true)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_MAIN();
