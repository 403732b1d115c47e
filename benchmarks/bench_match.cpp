// Motion matching beside graph steering, on the same database and the same requests (not a timed
// test: figures to read and compare; docs/synthesis.md quotes them).
//
// Database: the shared Bandai Namco locomotion (dataset 2, 86 clips, 13,037 frames at 30 fps)
// built with default parameters; without the shared data, nothing is measured.
//   (1) scripted requests: turns of 45, 90, 135 and 180 degrees every 3 s at walking speed, then
//       speed changes (walk, run, walk, stop, walk): per method, settle time by turn (median, 90th
//       percentile), heading error once settled, discontinuity of each switch or transition (share
//       at most 1.0, 99th percentile), foot skate free and with feet locked, switches per second.
//   (2) 10 minutes of pseudo-random requests (a new one every 3 s), the same figures.
//   (3) query time, exact, one core, at three sizes: Bandai; one hour (108,000 frames) and four
//       hours (432,000) made of its clips mirrored and time-warped (0.75x to 1.25x), each driven
//       by (2)'s requests; every query replayed by brute force (the same answer, checked) to
//       time the scan the acceleration replaces.
//   (4) 100 matched characters, each with its own requests, stepping together: wall time per
//       frame for all of them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "bench_util.h"
#include "segue/base/file.h"
#include "segue/clip/contacts.h"
#include "segue/clip/units.h"
#include "segue/clip/edit.h"
#include "segue/database/database.h"
#include "segue/match/features.h"
#include "segue/retarget/mirror.h"
#include "segue/synth/matching.h"
#include "segue/synth/synthesizer.h"

namespace fs = std::filesystem;
using namespace segue;
using bench::Clock;
using bench::pct;
using bench::since;

namespace {
double mean(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
constexpr double kDeg = kPi / 180;

// Turns of 45..180 degrees at walking speed, then speed changes; `turn_of[i]`: command i's turn
// in degrees (-1: a speed change).
std::vector<SynthOptions::SteerCommand> scripted(std::vector<int>& turn_of) {
  const int turns[] = {45, 90, 135, 180, -45, -90, -135, 180, 90, -90, 45, -45, 135, -135, 90, -90, 180, 45, -135, 90};
  std::vector<SynthOptions::SteerCommand> s{{0, 0, 1.3}};
  turn_of = {0};
  double yaw = 0, t = 0;
  for (const int d : turns) {
    t += 3;
    yaw += d * kDeg;
    s.push_back({t, yaw, 1.3});
    turn_of.push_back(std::abs(d));
  }
  for (const double v : {3.5, 1.3, 0.0, 1.3}) {
    t += 3;
    s.push_back({t, yaw, v});
    turn_of.push_back(-1);
  }
  return s;
}

std::vector<SynthOptions::SteerCommand> random_requests(double seconds, std::uint64_t seed, std::vector<int>& turn_of) {
  std::mt19937_64 rng(seed);
  std::vector<SynthOptions::SteerCommand> s;
  double yaw = 0;
  turn_of.clear();
  for (int k = 0; k * 3 < seconds; ++k) {
    const int d = k == 0 ? 0 : static_cast<int>(rng() % 8) * 45 - 135;  // -135..180 degrees
    yaw += d * kDeg;
    s.push_back({3.0 * k, yaw, rng() % 4 == 0 ? 3.5 : 1.3});
    turn_of.push_back(std::abs(d));
  }
  return s;
}

struct Figures {
  std::vector<double> settle[4];  // 45, 90, 135, 180
  double heading_error = 0, disc_share = 0, disc_p99 = 0, skate_free = 0, skate_locked = 0, switches = 0, query_mean = 0, query_p99 = 0;
  // Speed changes: per request, seconds until the root's speed (over 1/3 s) stays within 20% of
  // it (-1: never); a stop's speed at its end.
  std::vector<std::pair<double, double>> speed_settle;  // (requested m/s, seconds)
  double stop_speed = -1;
  std::size_t joins = 0;
};

Result<Figures> measure(const MotionDatabase& db, SynthMode mode, const std::vector<SynthOptions::SteerCommand>& cmds, const std::vector<int>& turn_of,
                        const std::string& clip) {
  SynthOptions o;
  o.mode = mode;
  o.clip = clip;
  o.steer = cmds;
  o.seconds = cmds.back().time + 3;
  // SEGUE_MATCH_TUNING="velocity_half_life facing_half_life max_correction correction_time bias" tries others.
  if (const char* e = std::getenv("SEGUE_MATCH_TUNING"))
    std::sscanf(e, "%lf %lf %lf %lf %lf", &o.matching.velocity_half_life, &o.matching.facing_half_life, &o.matching.max_correction, &o.matching.correction_time,
                &o.matching.continue_bias);
  Figures f;
  for (const bool lock : {false, true}) {
    o.lock_feet = lock;
    auto r = synthesize(db, o);
    if (!r) return r.error();
    const SynthReport& p = r->report;
    if (lock) {
      f.skate_locked = p.foot_skate_mean_cm;
      continue;
    }
    f.skate_free = p.foot_skate_mean_cm;
    for (std::size_t i = 1; i < p.steer_settle_s.size() && i < turn_of.size(); ++i)
      if (turn_of[i] > 0) f.settle[std::min(3, turn_of[i] / 45 - 1)].push_back(p.steer_settle_s[i]);
    f.heading_error = p.steer_heading_error_deg;
    std::vector<double> d;
    for (const auto& t : p.transitions) d.push_back(t.discontinuity);
    f.joins = d.size();
    f.disc_share = d.empty() ? 1 : static_cast<double>(std::count_if(d.begin(), d.end(), [](double x) { return x <= 1.0; })) / static_cast<double>(d.size());
    f.disc_p99 = pct(d, 0.99);
    f.switches = p.switches_per_second;
    f.query_mean = p.match_query_us_mean;
    f.query_p99 = p.match_query_us_p99;
    const Clip& out = r->clip;
    const double dt = out.frame_time(), u = standard_metres_per_unit(db.skeleton);
    const int w = 10, n = out.num_frames();
    const auto speed_at = [&](int k) {
      const Vec3 step = out.translation(k, 0) - out.translation(k - w, 0);
      return std::hypot(step.x, step.z) * u / (w * dt);
    };
    for (std::size_t i = 1; i < cmds.size() && i < turn_of.size(); ++i) {
      if (turn_of[i] >= 0) continue;
      const int a = static_cast<int>(std::lround(cmds[i].time / dt)),
                b = std::min(n, i + 1 < cmds.size() ? static_cast<int>(std::lround(cmds[i + 1].time / dt)) : n);
      if (cmds[i].speed == 0) {
        f.stop_speed = speed_at(b - 1);
        continue;
      }
      int settle = -1;
      for (int k = b - 1; k >= std::max(a, w); --k) {
        if (std::fabs(speed_at(k) - cmds[i].speed) > 0.2 * cmds[i].speed) break;
        settle = k;
      }
      f.speed_settle.push_back({cmds[i].speed, settle < 0 ? -1 : (settle - a) * dt});
    }
  }
  return f;
}

void print(const char* name, const Figures& f) {
  std::printf("  %-8s", name);
  for (int k = 0; k < 4; ++k) std::printf(" %3d: %.2f/%.2f s", 45 * (k + 1), pct(f.settle[k], 0.5), pct(f.settle[k], 0.9));
  std::printf(
      "\n  %-8s heading error %.1f deg; %zu joins, %.1f%% at most 1.0, 99th percentile %.2f; foot skate %.2f free, %.2f locked cm/frame; %.2f switches/s", "",
      f.heading_error, f.joins, 100 * f.disc_share, f.disc_p99, f.skate_free, f.skate_locked, f.switches);
  if (f.query_mean > 0) std::printf("; query %.1f us mean, %.1f us p99", f.query_mean, f.query_p99);
  std::printf("\n");
  if (!f.speed_settle.empty() || f.stop_speed >= 0) {
    std::printf("  %-8s speed changes:", "");
    for (const auto& [v, t] : f.speed_settle) {
      if (t < 0)
        std::printf(" to %.1f m/s never within 20%%;", v);
      else
        std::printf(" to %.1f m/s within 20%% after %.2f s;", v, t);
    }
    if (f.stop_speed >= 0) std::printf(" a stop request ends at %.2f m/s (the database has no standing clips)", f.stop_speed);
    std::printf("\n");
  }
}

// `target` frames of motion from `base`'s clips: mirrored and time-warped copies (no transitions:
// matching needs only the clips, their contacts and features).
MotionDatabase made_of(const MotionDatabase& base, int target) {
  MotionDatabase m;
  m.skeleton = base.skeleton;
  m.match_schema = base.match_schema;
  const auto map = mirror_map(base.skeleton);
  const auto joints = std::move(schema_joints(m.match_schema, m.skeleton)).value();
  const int lf = m.skeleton.find("LeftFoot"), rf = m.skeleton.find("RightFoot");
  int frames = 0;
  for (int pass = 0; frames < target; ++pass) {
    const bool mirror = pass % 2 == 1 && map.ok();
    const double speed = 1.0 + 0.025 * ((pass / 2) % 21 - 10);  // 0.75 .. 1.25
    for (std::size_t c = 0; c < base.clips.size() && frames < target; ++c) {
      Clip clip = mirror ? mirror_clip(base.clips[c], *map) : base.clips[c];
      if (speed != 1.0) {
        const double ft = clip.frame_time();
        clip = clip_resample(clip, ft * speed);
        clip.set_frame_time(ft);
      }
      if (frames + clip.num_frames() > target) clip = clip_slice(clip, 0, target - frames);
      if (clip.num_frames() < 2) break;
      m.info.clips.push_back("p" + std::to_string(pass) + "_" + base.info.clips[c]);
      m.info.clip_first_row.push_back(frames);
      m.info.clip_frames.push_back(clip.num_frames());
      frames += clip.num_frames();
      const auto contacts = foot_contacts(m.skeleton, clip, lf, rf);
      m.contacts.insert(m.contacts.end(), contacts.begin(), contacts.end());
      clip_match_features(m.skeleton, clip, m.match_schema, joints, m.match_features);
      m.clips.push_back(std::move(clip));
    }
  }
  m.info.frames = frames;
  return m;
}

// Drives one matched character through `cmds`, replaying every query by brute force.
int query_times(const char* name, const MotionDatabase& db, const std::vector<SynthOptions::SteerCommand>& cmds) {
  const auto t_build = Clock::now();
  auto search = MatchSearch::build(db, {}, MatchTuning{});
  if (!search) return std::fprintf(stderr, "%s\n", search.error().to_string().c_str()), 1;
  const double build_s = since(t_build);
  MatchOptions mo;
  auto mm = Matching::create(db, mo, *search);
  if (!mm) return std::fprintf(stderr, "%s\n", mm.error().to_string().c_str()), 1;
  const double dt = db.clips.front().frame_time();
  const int n = static_cast<int>((cmds.back().time + 3) / dt);
  const MatchIndex& idx = (*search)->index();
  const int skip = static_cast<int>(std::lround(MatchTuning{}.ignore_surrounding / dt));
  const float bias = static_cast<float>(MatchTuning{}.continue_bias);
  std::vector<double> fast_us, brute_us, with_inc, without_inc;
  long long boxes = 0, rows = 0, differ = 0;
  std::size_t c = 0;
  for (int k = 1; k < n; ++k) {
    while (c + 1 < cmds.size() && cmds[c + 1].time <= k * dt) ++c;
    const int r = mm->stream().row();
    const long long before = mm->searches();
    mm->step({cmds[c].yaw, cmds[c].speed});
    if (mm->searches() == before) continue;
    fast_us.push_back(mm->query_us().back());
    // The same query again, timed alone (without building it), then by brute force.
    const std::vector<float> q = mm->query();
    const bool ok = db.clips.empty() ? false : (r + 1 < idx.rows() && idx.allowed(r + 1) && DatabaseRows(db).can_play_on(r));
    const MatchIndex::Match inc = ok ? MatchIndex::Match{r, idx.cost(r, q)} : MatchIndex::Match{};
    MatchIndex::Stats st;
    auto t0 = Clock::now();
    const auto a = idx.search(q, bias, r - skip, r + skip, inc, &st);
    const double us = since(t0) * 1e6;
    t0 = Clock::now();
    const auto b = idx.brute_force(q, bias, r - skip, r + skip, inc);
    brute_us.push_back(since(t0) * 1e6);
    fast_us.back() = us;
    (ok ? with_inc : without_inc).push_back(us);
    boxes += st.boxes;
    rows += st.rows;
    if (a.row != b.row || a.cost != b.cost) ++differ;
  }
  const double qn = static_cast<double>(fast_us.size());
  std::printf(
      "  %-28s %7d frames: exact search %6.1f us mean, %6.1f us p99; brute force %7.1f us mean (%.0fx); %.0f boxes and %.0f rows tested per query; "
      "%lld of %zu answers differ from brute force; index built in %.0f ms\n",
      name, db.info.frames, mean(fast_us), pct(fast_us, 0.99), mean(brute_us), mean(brute_us) / std::max(1e-9, mean(fast_us)), static_cast<double>(boxes) / qn,
      static_cast<double>(rows) / qn, differ, fast_us.size(), build_s * 1e3);
  std::printf("  %-28s searches with a frame playing on: %zu, %.1f us mean; forced (the playing frame may not go on): %zu, %.1f us mean\n", "", with_inc.size(),
              mean(with_inc), without_inc.size(), mean(without_inc));
  return differ == 0 ? 0 : 1;
}
}  // namespace

int main() {
  const std::vector<std::string> files = bench::bandai_dataset2(SEGUE_SHARED_DATA);
  if (files.empty()) {
    std::printf("shared data absent (%s/bandai-namco): nothing to measure\n", SEGUE_SHARED_DATA);
    return 0;
  }
  const fs::path tmp = fs::temp_directory_path() / "segue_bench_match";
  fs::create_directories(tmp);
  const std::string path = (tmp / "bandai.db").string();
  if (auto b = build_database(path, files); !b) return std::fprintf(stderr, "%s\n", b.error().to_string().c_str()), 1;
  if (const char* f = std::getenv("SEGUE_MATCH_SCHEMA")) {  // another feature schema (a JSON file) to try
    auto text = read_text_file(f);
    if (!text) return std::fprintf(stderr, "%s\n", text.error().to_string().c_str()), 1;
    auto schema = schema_from_text(*text, f);
    if (!schema) return std::fprintf(stderr, "%s\n", schema.error().to_string().c_str()), 1;
    if (auto r = set_match_schema(path, *schema); !r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
    std::printf("feature schema from %s\n", f);
  }
  auto db = load_database(path);
  if (!db) return std::fprintf(stderr, "%s\n", db.error().to_string().c_str()), 1;
  const std::string start = "dataset-2_walk_normal_001";
  std::printf("database: the shared Bandai Namco locomotion, %zu clips, %d frames; settle times median/90th percentile by turn\n", db->clips.size(),
              db->info.frames);

  std::vector<int> turn_of;
  const auto script = scripted(turn_of);
  std::vector<int> rturn;
  const auto rnd = random_requests(600, 7, rturn);
  const bool queries_only = std::getenv("SEGUE_BENCH_QUERIES") != nullptr;  // (3) and (4) only
  if (!queries_only) {
    std::printf("\n(1) scripted requests (%zu; turns of 45-180 degrees, then walk/run/walk/stop/walk)\n", script.size());
    for (const auto mode : {SynthMode::Steer, SynthMode::Match}) {
      auto f = measure(*db, mode, script, turn_of, start);
      if (!f) return std::fprintf(stderr, "%s\n", f.error().to_string().c_str()), 1;
      print(mode == SynthMode::Steer ? "graph" : "matching", *f);
    }
    if (std::getenv("SEGUE_BENCH_QUICK")) return 0;  // (1) only, for tuning
    std::printf("\n(2) 10 minutes of random requests (a new one every 3 s)\n");
    for (const auto mode : {SynthMode::Steer, SynthMode::Match}) {
      auto f = measure(*db, mode, rnd, rturn, start);
      if (!f) return std::fprintf(stderr, "%s\n", f.error().to_string().c_str()), 1;
      print(mode == SynthMode::Steer ? "graph" : "matching", *f);
    }
  }

  std::printf("\n(3) query time, exact, one core (targets: under 10 us mean at one hour, under 30 us at four hours)\n");
  int bad = query_times("Bandai", *db, rnd);
  {
    const MotionDatabase hour = made_of(*db, 108000);
    bad |= query_times("one hour", hour, rnd);
  }
  {
    const MotionDatabase four = made_of(*db, 432000);
    bad |= query_times("four hours", four, rnd);
  }

  std::printf("\n(4) 100 matched characters on Bandai, each with its own requests (target under 2 ms per frame for all)\n");
  {
    auto search = MatchSearch::build(*db, {}, MatchTuning{});
    if (!search) return 1;
    std::vector<Matching> crowd;
    std::vector<std::vector<SynthOptions::SteerCommand>> cmds;
    for (int i = 0; i < 100; ++i) {
      MatchOptions mo;
      mo.start_at = {0, 3.0 * (i % 10) / standard_metres_per_unit(db->skeleton), 3.0 * (i / 10) / standard_metres_per_unit(db->skeleton)};
      auto m = Matching::create(*db, mo, *search);
      if (!m) return 1;
      crowd.push_back(std::move(m).value());
      std::vector<int> t;
      cmds.push_back(random_requests(60, 100 + static_cast<std::uint64_t>(i), t));
    }
    const double dt = db->clips.front().frame_time();
    std::vector<double> ms;
    std::vector<std::size_t> at(100, 0);
    for (int k = 1; k < static_cast<int>(60 / dt); ++k) {
      const auto t0 = Clock::now();
      for (std::size_t i = 0; i < crowd.size(); ++i) {
        auto& c = cmds[i];
        while (at[i] + 1 < c.size() && c[at[i] + 1].time <= k * dt) ++at[i];
        crowd[i].step({c[at[i]].yaw, c[at[i]].speed});
      }
      ms.push_back(since(t0) * 1e3);
    }
    long long searches = 0;
    for (const auto& c : crowd) searches += c.searches();
    std::printf("  %zu characters, 60 s: %.3f ms per frame mean, %.3f ms p99, %.3f ms worst; %.1f searches per frame\n", crowd.size(), mean(ms), pct(ms, 0.99),
                pct(ms, 1.0), static_cast<double>(searches) / static_cast<double>(ms.size()));
  }
  return bad;
}
