// Published quality metrics and the join tail (issue 29), figures to read and compare.
//
// Database: the shared Bandai Namco locomotion, dataset 2, built with defaults from the clips
// whose number is not a multiple of 5; those 17 are held out (they are the unseen clips).
//   (1) segue eval's tables: LAFAN1 in-betweening (L2Q, L2P, NPSS at 5/15/30/45 frames) with
//       its zero-velocity and interpolation baselines on the same windows, the foot skating
//       ratio, responsiveness and joins (docs/evaluation.md);
//   (2) every mode's joins with the join limit (max_join_score 1.0, the default) and without it
//       (0), p50/p90/p99/max per kind of join: within one clip, between clips of one kind
//       (the name without its number), between kinds; 20 random walks of 60 s, three steering
//       and three matching scripts (reversals at walk and run speed, a script of turns), two paths.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <string>

#include "bench_util.h"
#include "segue/database/database.h"
#include "segue/eval/evaluation.h"
#include "segue/synth/synthesizer.h"

namespace fs = std::filesystem;
using namespace segue;
using bench::Clock;
using bench::pct;
using bench::since;

namespace {
std::string kind_of(const std::string& clip) { return std::regex_replace(clip, std::regex("_[0-9]+$"), ""); }

void joins_table(const MotionDatabase& db) {
  const double d = kPi / 180;
  std::vector<std::pair<std::string, SynthOptions>> runs;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SynthOptions o;
    o.seconds = 60;
    o.seed = seed;
    runs.emplace_back("random", o);
  }
  const std::vector<std::vector<SynthOptions::SteerCommand>> scripts = {
      {{0, 0, 1.3}, {3, 180 * d, 1.3}}, {{0, 0, 1.3}, {3, 180 * d, 3.5}}, {{0, 0, 1.3}, {2, 90 * d, 1.3}, {4, 180 * d, 2.5}, {6, 270 * d, 1.3}, {8, 0, 3.5}}};
  for (const SynthMode m : {SynthMode::Steer, SynthMode::Match})
    for (const auto& s : scripts) {
      SynthOptions o;
      o.mode = m;
      o.seconds = 10;
      o.steer = s;
      runs.emplace_back(std::string(synth_mode_name(m)), o);
    }
  for (const char* shape : {"square:4", "eight:3"}) {
    SynthOptions o;
    o.mode = SynthMode::Path;
    o.seconds = 0;
    o.path = *path_shape(shape);
    runs.emplace_back("path", o);
  }
  for (const double limit : {0.0, 1.0}) {
    std::map<std::string, std::vector<double>> by;
    for (auto [mode, o] : runs) {
      o.max_join_score = limit;
      auto r = synthesize(db, o);
      if (!r) continue;
      for (const auto& t : r->report.transitions) {
        const std::string k = t.from_clip == t.to_clip ? "same clip" : kind_of(t.from_clip) == kind_of(t.to_clip) ? "same kind" : "other kind";
        by[mode + " / " + k].push_back(t.discontinuity);
        by[mode].push_back(t.discontinuity);
      }
    }
    std::printf("joins with max_join_score %.1f%s:\n", limit, limit > 0 ? " (the default)" : " (no limit)");
    for (const auto& [k, v] : by)
      std::printf("  %-20s %5zu joins  p50 %.2f  p90 %.2f  p99 %.2f  max %.2f  above 1.0: %td\n", k.c_str(), v.size(), pct(v, 0.5), pct(v, 0.9), pct(v, 0.99),
                  *std::max_element(v.begin(), v.end()), std::count_if(v.begin(), v.end(), [](double x) { return x > 1.0; }));
  }
}
}  // namespace

int main() {
  const auto files = bench::bandai_dataset2(SEGUE_SHARED_DATA);
  if (files.empty()) return std::printf("the shared Bandai Namco data is absent: nothing to measure\n"), 0;
  std::vector<std::string> train, held;
  for (const std::string& f : files) {
    const std::string stem = fs::path(f).stem().string();
    (std::atoi(stem.substr(stem.rfind('_') + 1).c_str()) % 5 == 0 ? held : train).push_back(f);
  }
  const fs::path tmp = fs::temp_directory_path() / "segue_bench_eval";
  fs::create_directories(tmp);
  const std::string path = (tmp / "train.sqlite").string();
  auto t = Clock::now();
  if (auto b = build_database(path, train); !b) return std::fprintf(stderr, "%s\n", b.error().to_string().c_str()), 1;
  auto db = load_database(path);
  if (!db) return std::fprintf(stderr, "%s\n", db.error().to_string().c_str()), 1;
  auto clips = load_held_out(*db, held);
  if (!clips) return std::fprintf(stderr, "%s\n", clips.error().to_string().c_str()), 1;
  std::printf("database: %zu Bandai dataset-2 clips built in %.2f s; %zu held out\n\n(1) segue eval\n", train.size(), since(t), held.size());
  t = Clock::now();
  const EvalOptions options;
  auto r = evaluate(*db, *clips, options);
  if (!r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
  std::fputs(eval_to_text(*r).c_str(), stdout);
  std::printf("  (took %.2f s)\n\n(2) the join tail, per mode and kind of join\n", since(t));
  joins_table(*db);
  return 0;
}
