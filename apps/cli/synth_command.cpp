// segue synth: new motion from a motion database.
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "segue/io/bvh.h"
#include "segue/io/file.h"
#include "segue/io/gltf.h"
#include "segue/io/load.h"
#include "segue/io/motion.h"
#include "segue/synth/synthesizer.h"

namespace segue::cli {
namespace {

struct SynthFlags {
  std::string db, out, mode = "random", clip, plan, blend = "inertialize", report, path, shape;
  int frame = 0;
  double seconds = 10, half_life = 0.1, threshold = 0, progress = 1.0, lookahead = 1.33;
  bool fix_feet = false;
  std::uint64_t seed = 1;
};

int fail(const std::string& m, int code = kBadInput) {
  std::fprintf(stderr, "segue: %s\n", m.c_str());
  return code;
}

int run_synth(const SynthFlags& f) {
  SynthOptions o;
  if (f.mode == "random") o.mode = SynthMode::Random;
  else if (f.mode == "base") o.mode = SynthMode::Base;
  else if (f.mode == "plan") o.mode = SynthMode::Plan;
  else if (f.mode == "path") o.mode = SynthMode::Path;
  else return fail("--mode: random, base, plan or path", kUsage);
  if (f.blend == "inertialize") {
    o.join = JoinMethod::Inertialize;
  } else if (f.blend.rfind("frames:", 0) == 0) {
    o.join = JoinMethod::InBetween;
    try {
      o.in_between = std::stoi(f.blend.substr(7));
    } catch (const std::exception&) {
      return fail("--blend frames:N needs a number of frames", kUsage);
    }
    if (o.in_between < 0 || o.in_between > 120) return fail("--blend frames:N: N in 0..120", kUsage);
  } else {
    return fail("--blend: inertialize or frames:N", kUsage);
  }
  o.clip = f.clip;
  o.start_frame = f.frame;
  o.seconds = f.seconds;
  o.seed = f.seed;
  o.half_life = f.half_life;
  o.min_probability = f.threshold;
  o.lock_feet = f.fix_feet;
  o.progress_weight = f.progress;
  o.lookahead = f.lookahead;
  if (o.mode == SynthMode::Plan) {
    if (f.plan.empty()) return fail("--mode plan needs --plan FILE", kUsage);
    std::ifstream in(f.plan);
    if (!in) return fail(f.plan + ": cannot read");
    try {
      const auto j = nlohmann::json::parse(in);
      for (const auto& s : j.at("transitions"))
        o.plan.push_back({s.at("from_clip").get<std::string>(), s.at("from_frame").get<int>(), s.at("to_clip").get<std::string>(), s.at("to_frame").get<int>()});
    } catch (const nlohmann::json::exception& e) {
      return fail(f.plan + ": expected {\"transitions\": [{\"from_clip\", \"from_frame\", \"to_clip\", \"to_frame\"}, ...]}: " + e.what());
    }
  }
  if (o.mode == SynthMode::Path) {
    if (!f.shape.empty()) {
      auto p = path_shape(f.shape);
      if (!p) return fail(p.error().message, kUsage);
      o.path = std::move(p).value();
    } else if (!f.path.empty()) {
      std::ifstream in(f.path);
      if (!in) return fail(f.path + ": cannot read");
      try {
        const auto j = nlohmann::json::parse(in);
        for (const auto& q : j.at("points")) o.path.push_back({q.at(0).get<double>(), q.at(1).get<double>()});
      } catch (const nlohmann::json::exception& e) {
        return fail(f.path + ": expected {\"points\": [[x, z], ...]} in metres: " + e.what());
      }
    } else {
      return fail("--mode path needs --path FILE or --path-shape NAME", kUsage);
    }
  }
  auto db = load_database(f.db);
  if (!db) return fail(db.error().to_string());
  auto r = synthesize(*db, o);
  if (!r) return fail(r.error().to_string());
  const bool glb = f.out.size() > 4 && f.out.compare(f.out.size() - 4, 4, ".glb") == 0;
  if (auto s = glb ? save_glb(db->skeleton, r->clip, f.out) : save_bvh(bvh_from_motion(db->skeleton, r->clip), f.out); !s) return fail(s.error().to_string());
  const SynthReport& rep = r->report;
  std::printf("wrote %s: %d frames (%.1f s), %zu transitions%s; discontinuity max %.2f (1.0 = the capture's 99th percentile), foot skate %.2f cm/frame mean "
              "(max %.2f) over %d contact foot-frames; %.1f ms\n",
              f.out.c_str(), r->clip.num_frames(), r->clip.duration(), rep.transitions.size(), rep.cropped ? ", cropped at a dead end" : "", rep.discontinuity_max,
              rep.foot_skate_mean_cm, rep.foot_skate_max_cm, rep.contact_frames, rep.seconds_taken * 1e3);
  if (o.mode == SynthMode::Path)
    std::printf("path %.1f m %s: root within %.3f m RMS (max %.3f m) of it; planned in %.1f ms (%.1f ms per 10 m)%s\n", rep.path_length_m,
                rep.path_completed ? "completed" : "NOT completed", rep.path_rms_m, rep.path_max_m, rep.planning_seconds * 1e3,
                rep.path_length_m > 0 ? rep.planning_seconds * 1e4 / rep.path_length_m : 0.0,
                rep.path_rms_m > 0.3 ? " (followed as well as the motion allows: too tight for it)" : "");
  if (!f.report.empty())
    if (auto s = write_file_atomic(f.report, report_json(rep, o, r->clip.frame_time()) + "\n"); !s) return fail(s.error().to_string());
  return kOk;
}
}  // namespace

void add_export_command(CLI::App& app, int& rc) {
  struct Flags {
    std::string in, to;
  };
  auto f = std::make_shared<Flags>();
  auto* c = app.add_subcommand("export", "Export a motion (.bvh, .amc) as glTF 2.0 binary (.glb: skeleton, skin, animation)");
  c->add_option("in", f->in, "Motion file")->required()->check(CLI::ExistingFile);
  c->add_option("--to", f->to, "Output .glb")->required();
  c->callback([f, &rc] {
    if (f->to.size() < 4 || f->to.compare(f->to.size() - 4, 4, ".glb") != 0) {
      rc = fail("--to: a .glb file (.blend export is not built yet)", kUsage);
      return;
    }
    auto m = load_motion(f->in);
    if (!m) {
      rc = fail(m.error().to_string());
      return;
    }
    if (auto s = save_glb(m->motion.skeleton, m->motion.clip, f->to); !s) {
      rc = fail(s.error().to_string());
      return;
    }
    std::printf("wrote %s (%d joints, %d frames)\n", f->to.c_str(), m->motion.skeleton.num_joints(), m->motion.clip.num_frames());
    rc = kOk;
  });
}

void add_synth_command(CLI::App& app, int& rc) {
  auto f = std::make_shared<SynthFlags>();
  auto* c = app.add_subcommand("synth", "Synthesize motion from a motion database: base clip, random walk or a plan of chosen transitions");
  c->add_option("db", f->db, "Motion database (segue build)")->required()->check(CLI::ExistingFile);
  c->add_option("--out", f->out, "Output .bvh or .glb (on the database's skeleton)")->required();
  c->add_option("--mode", f->mode, "random, base, plan or path")->capture_default_str();
  c->add_option("--clip", f->clip, "Start clip (base: the clip to play)");
  c->add_option("--frame", f->frame, "Start frame in the clip");
  c->add_option("--seconds", f->seconds, "Length of the output")->capture_default_str()->check(CLI::PositiveNumber);
  c->add_option("--seed", f->seed, "Random seed (same database, same seed: same motion)")->capture_default_str();
  c->add_option("--plan", f->plan, "JSON {\"transitions\": [{\"from_clip\", \"from_frame\", \"to_clip\", \"to_frame\"}, ...]} (options: segue transitions)");
  c->add_option("--path", f->path, "--mode path: JSON {\"points\": [[x, z], ...]} in metres (starts where the motion starts, along its first segment)");
  c->add_option("--path-shape", f->shape, "--mode path: line:L, circle:R, s:L or square:S (metres)");
  c->add_option("--progress-weight", f->progress, "--mode path: reward per metre of progress against squared metres of deviation")->capture_default_str();
  c->add_option("--lookahead", f->lookahead, "--mode path: seconds of motion the search looks ahead")->capture_default_str();
  c->add_option("--blend", f->blend, "inertialize, or frames:N (the seed's N in-between frames, between different clips)")->capture_default_str();
  c->add_option("--half-life", f->half_life, "Inertialization half-life in seconds")->capture_default_str()->check(CLI::PositiveNumber);
  c->add_option("--threshold", f->threshold, "Only transitions with probability at least this (raise the database's)");
  c->add_flag("--fix-feet", f->fix_feet, "Lock feet in contact with two-bone IK (also across joins)");
  c->add_option("--report", f->report, "Write the quality report (JSON): transitions, discontinuity, foot skate, time");
  c->callback([f, &rc] { rc = run_synth(*f); });
}

}  // namespace segue::cli
