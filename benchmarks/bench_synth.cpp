// Synthesis speed with its quality beside it (not a timed test: figures to read and compare).
//
// Database: the shared Bandai Namco locomotion (dataset 2, 86 clips at 30 fps) built with
// default parameters; without the shared data, the built-in sample motions.
//   (1) a random walk of one hour (108,000 frames at 30 fps): inertialized (the default), with
//       the 2003 thesis's 8 in-between frames, and inertialized with locked feet; target under 1 s.
//   (2) path following on the fixed paths: planning time per metre and per 10 m (target
//       under 100 ms per 10 m), RMS distance to the path.
//   (3) steering: 10 minutes driven by a fixed pseudo-random script (a new direction every 3 s,
//       turns of up to 135 degrees, walk or run speed): wall time of one step (mean, 99th
//       percentile, worst; target under 1 ms), heading settle times, heading error.
// Each line carries the report's discontinuity (1.0 = the capture's 99th percentile) and foot skate.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>

#include "bench_util.h"
#include "segue/database/database.h"
#include "segue/io/bvh.h"
#include "segue/io/motion.h"
#include "segue/sample/locomotion.h"
#include "segue/synth/spline.h"
#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"

namespace fs = std::filesystem;
using namespace segue;
using bench::Clock;
using bench::pct;
using bench::since;

int main() {
  const fs::path tmp = fs::temp_directory_path() / "segue_bench_synth";
  fs::create_directories(tmp);
  std::vector<std::string> inputs;
  const fs::path bandai = fs::path(SEGUE_SHARED_DATA) / "bandai-namco";
  std::string start_clip;
  if (fs::exists(bandai)) {
    for (const auto& e : fs::directory_iterator(bandai))
      if (e.path().filename().string().rfind("dataset-2_", 0) == 0) inputs.push_back(e.path().string());
    std::sort(inputs.begin(), inputs.end());
    start_clip = "dataset-2_walk_normal_001";
    std::printf("database: the shared Bandai Namco locomotion, %zu clips\n", inputs.size());
  } else {
    const Skeleton s = sample_humanoid();
    fs::create_directories(tmp / "clips");
    for (const auto& spec : builtin_sample_specs()) {
      const std::string p = (tmp / "clips" / (spec.name + ".bvh")).string();
      if (!save_bvh(bvh_from_motion(s, generate_locomotion(s, spec, 30)), p).ok()) return 1;
      inputs.push_back(p);
    }
    start_clip = "walk";
    std::printf("database: the built-in sample motions (shared data absent)\n");
  }
  const std::string db_path = (tmp / "synth.db").string();
  auto t = Clock::now();
  if (auto b = build_database(db_path, inputs); !b) return std::fprintf(stderr, "%s\n", b.error().to_string().c_str()), 1;
  auto db = load_database(db_path);
  if (!db) return std::fprintf(stderr, "%s\n", db.error().to_string().c_str()), 1;
  std::printf("  built and loaded in %.2f s: %d frames, %zu transitions\n", since(t), db->info.frames, db->transitions.size());
  t = Clock::now();
  const double p99 = capture_p99_angular_acceleration(*db);
  std::printf("  capture's 99th-percentile angular acceleration %.0f rad/s^2 (computed in %.1f ms, part of every synthesis below)\n\n", p99, since(t) * 1e3);

  std::printf("(1) random walk, one hour (108,000 frames at 30 fps), seed 1; target under 1 s\n");
  for (int variant = 0; variant < 3; ++variant) {
    SynthOptions o;
    o.seconds = 3600;
    o.seed = 1;
    if (variant == 1) {
      o.join = JoinMethod::InBetween;
      o.in_between = 8;
    }
    o.lock_feet = variant == 2;
    auto r = synthesize(*db, o);
    if (!r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
    const SynthReport& p = r->report;
    std::printf("  %-28s %6.3f s (%.0fx real time; %.2f of the 1 s target): %zu transitions, discontinuity max %.2f, foot skate %.3f cm/frame\n",
                variant == 0       ? "inertialized"
                    : variant == 1 ? "8 in-between frames"
                                   : "inertialized, feet locked",
                p.seconds_taken, 3600 / p.seconds_taken, p.seconds_taken, p.transitions.size(), p.discontinuity_max, p.foot_skate_mean_cm);
  }

  std::printf("\n(2) path following (beam 32, look-ahead 1.33 s); target under 100 ms per 10 m, within 0.3 m RMS (0.15 m for the spline paths)\n");
  std::printf("    branching per action (options grouped by pose clusters) and per transition (the 8 most probable, the default)\n");
  // Spline paths as path files give them (synth/spline.h): an S through 5 control points, and a
  // cubic Bezier bend.
  const std::vector<GroundPoint> s_control = {{0, 0}, {1.5, 5}, {-1.5, 10}, {1.5, 15}, {0, 20}};
  const std::vector<GroundPoint> bend = {{0, 0}, {0, 4}, {2, 8}, {6, 8}, {10, 8}, {12, 4}, {12, 0}};
  for (const char* shape : {"line:20", "circle:3", "s:20", "eight:3", "square:6", "catmull-rom S 20 m", "bezier bend"}) {
    for (const bool by_action : {true, false}) {
      SynthOptions o;
      o.mode = SynthMode::Path;
      o.seconds = 0;  // as long as the path needs
      o.clip = start_clip;
      o.search_actions = by_action;
      const std::string name = shape;
      if (name == "catmull-rom S 20 m")
        o.path = std::move(sample_spline(SplineKind::CatmullRom, s_control)).value();
      else if (name == "bezier bend")
        o.path = std::move(sample_spline(SplineKind::Bezier, bend)).value();
      else
        o.path = std::move(path_shape(shape)).value();
      auto r = synthesize(*db, o);
      if (!r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
      const SynthReport& p = r->report;
      std::printf("  %-18s %-10s %5.1f m: planning %6.1f ms (%.1f ms per 10 m), %.3f m RMS (max %.2f)%s%s, discontinuity max %.2f\n", shape,
                  by_action ? "actions" : "transitions", p.path_length_m, p.planning_seconds * 1e3, p.planning_seconds * 1e4 / p.path_length_m, p.path_rms_m,
                  p.path_max_m, p.path_completed ? "" : ", not completed", p.path_too_tight ? ", too tight" : "", p.discontinuity_max);
    }
  }

  std::printf(
      "\n(2b) re-planning while a control point is dragged: a 10 m Catmull-Rom path through 4 points, its third point moved\n"
      "     20 times by 5 cm; each re-plan samples the spline and plans the whole path again; target under 50 ms\n");
  {
    std::vector<double> ms;
    double rms = 0;
    for (int k = 0; k < 20; ++k) {
      const std::vector<GroundPoint> control = {{0, 0}, {0.5, 3.5}, {-0.5 + 0.05 * k, 6.5}, {0, 10}};
      const auto t0 = Clock::now();
      SynthOptions o;
      o.mode = SynthMode::Path;
      o.seconds = 0;
      o.clip = start_clip;
      o.path = std::move(sample_spline(SplineKind::CatmullRom, control)).value();
      auto r = synthesize(*db, o);
      if (!r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
      ms.push_back(since(t0) * 1e3);
      rms = std::max(rms, r->report.path_rms_m);
    }
    std::printf("  re-plan (spline, search, joins and the report): mean %.1f ms, 95th percentile %.1f ms, worst %.1f ms; worst RMS %.3f m\n",
                std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size()), pct(ms, 0.95), pct(ms, 1.0), rms);
  }

  std::printf("\n(3) steering, 10 minutes, a new request every 3 s; target under 1 ms a step\n");
  {
    SynthOptions o;
    o.mode = SynthMode::Steer;
    o.clip = start_clip;
    o.seconds = 600;
    std::mt19937_64 rng(7);
    double yaw = 0;
    for (int k = 0; k * 3 < 600; ++k) {
      const double turn = (static_cast<double>(rng() % 7) - 3) * 45 * kPi / 180;  // -135..135 degrees
      yaw += turn;
      o.steer.push_back({3.0 * k, yaw, rng() % 4 == 0 ? 3.5 : 1.3});
    }
    // SEGUE_STEER_CORRECTION=deg/s and SEGUE_STEER_RESPONSE=seconds try other tunings.
    if (const char* e = std::getenv("SEGUE_STEER_CORRECTION")) o.steering.max_correction = std::atof(e);
    if (const char* e = std::getenv("SEGUE_STEER_RESPONSE")) o.steering.response_half_life = std::atof(e);
    std::printf("  tuning: correction up to %.0f deg/s, response half-life %.2f s\n", o.steering.max_correction, o.steering.response_half_life);
    std::vector<double> step_us;
    SteerOptions so;
    static_cast<StreamOptions&>(so) = o;
    static_cast<SteerTuning&>(so) = o.steering;
    so.clip = start_clip;
    auto st = Steering::create(*db, so);
    if (!st) return std::fprintf(stderr, "%s\n", st.error().to_string().c_str()), 1;
    const double dt = db->clips.front().frame_time();
    std::size_t c = 0;
    for (int k = 1; k < static_cast<int>(600 / dt); ++k) {
      while (c + 1 < o.steer.size() && o.steer[c + 1].time <= k * dt) ++c;
      const auto t0 = Clock::now();
      st->step({o.steer[c].yaw, o.steer[c].speed});
      step_us.push_back(since(t0) * 1e6);
    }
    double sum = 0;
    for (double v : step_us) sum += v;
    std::printf("  step: %.1f us mean, %.1f us 99th percentile, %.1f us worst (%.4f of the 1 ms target); %zu transitions\n",
                sum / static_cast<double>(step_us.size()), pct(step_us, 0.99), pct(step_us, 1.0), pct(step_us, 1.0) / 1e3, st->jumps().size());
    auto r = synthesize(*db, o);
    if (!r) return std::fprintf(stderr, "%s\n", r.error().to_string().c_str()), 1;
    const SynthReport& p = r->report;
    const auto& s = p.steer_settle_s;
    std::vector<double> by_turn[4];  // 0, 45, 90, 135 degrees
    for (std::size_t i = 1; i < s.size(); ++i) {
      const int k = static_cast<int>(std::lround(std::fabs(std::remainder(o.steer[i].yaw - o.steer[i - 1].yaw, 2 * kPi)) / (kPi / 4)));
      by_turn[std::min(k, 3)].push_back(s[i]);
    }
    for (int k = 1; k < 4; ++k)
      std::printf("  %3d-degree requests (%2zu): heading settles within 15 degrees after %.2f s median, %.2f s 90th percentile, %.2f s worst\n", 45 * k,
                  by_turn[k].size(), pct(by_turn[k], 0.5), pct(by_turn[k], 0.9), pct(by_turn[k], 1.0));
    std::printf("  heading error once settled %.1f degrees; discontinuity max %.2f; foot skate %.2f cm/frame (synthesis with its report: %.2f s)\n",
                p.steer_heading_error_deg, p.discontinuity_max, p.foot_skate_mean_cm, p.seconds_taken);
  }
  return 0;
}
