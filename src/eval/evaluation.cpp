#include "segue/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/clip/units.h"
#include "segue/io/load.h"
#include "segue/retarget/definition.h"
#include "segue/retarget/joint_map.h"
#include "segue/retarget/retarget.h"
#include "segue/synth/synthesizer.h"

namespace segue {

Result<std::vector<Clip>> load_held_out(const MotionDatabase& db, const std::vector<std::string>& files) {
  std::vector<Clip> out;
  std::optional<SkeletonDefinition> def;
  if (!db.info.definition.empty()) {
    auto d = find_definition(db.info.definition);
    if (!d) return d.error();
    def = std::move(d).value();
  }
  const double dt = db.clips.empty() ? 1.0 / 30 : db.clips.front().frame_time();
  for (const std::string& f : files) {
    auto lm = load_motion(f);
    if (!lm) return lm.error();
    Skeleton sk = lm->motion.skeleton;
    Clip clip = lm->motion.clip;
    if (def) {
      auto m = map_joints(sk, &clip, *def);
      if (!m) return Error(m.error().message, f);
      RetargetOptions ro;
      ro.measure = false;
      auto r = retarget(sk, clip, def->skeleton(), plan_onto_definition(*def, *m), ro);
      if (!r) return Error(r.error().message, f);
      sk = std::move(r->skeleton);
      clip = std::move(r->clip);
    }
    if (sk.signature() != db.skeleton.signature())
      return Error("held-out clip: its skeleton is not the database's (" + std::to_string(sk.num_joints()) + " joints against " +
                       std::to_string(db.skeleton.num_joints()) + "); a database built without retargeting takes clips of its own skeleton only",
                   f);
    if (std::fabs(clip.frame_time() - dt) > 1e-6) clip = clip_resample(clip, dt);
    out.push_back(std::move(clip));
  }
  return out;
}

namespace {
// The foot joints the ratio follows: each foot, or its first child (the toe) where that is lower
// in the rest pose.
std::vector<int> feet_of(const Skeleton& sk) {
  std::vector<int> out;
  for (const char* name : {"LeftFoot", "RightFoot"}) {
    const int f = sk.find(name);
    if (f < 0) continue;
    int pick = f;
    for (int j = 0; j < sk.num_joints(); ++j)
      if (sk.parent(j) == f && sk.offset(j).y < 0) pick = j;
    out.push_back(pick);
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}
}  // namespace

FootSkating foot_skating_ratio(const Skeleton& sk, std::span<const Clip> clips, double height_m, double speed_m_s) {
  FootSkating out;
  const auto feet = feet_of(sk);
  const double u = standard_metres_per_unit(sk);
  long long skating = 0;
  for (const Clip& c : clips) {
    std::vector<Vec3> prev;
    for (int f = 0; f < c.num_frames(); ++f) {
      auto p = fk_positions(sk, c, f);
      if (f > 0)
        for (const int j : feet) {
          ++out.foot_frames;
          const Vec3 d = p[j] - prev[j];
          const double v = std::hypot(d.x, d.z) * u / c.frame_time();
          if (p[j].y * u < height_m && prev[j].y * u < height_m && v > speed_m_s) ++skating;
        }
      prev = std::move(p);
    }
  }
  out.ratio = out.foot_frames ? static_cast<double>(skating) / static_cast<double>(out.foot_frames) : 0;
  return out;
}

namespace {
// Seconds from each request until the root's travel over the last 1/3 s is within 20 degrees
// of it (the rest of the request's time if never).
void responsiveness(const MotionDatabase& db, SynthMode mode, double turn_deg, EvalReport& rep) {
  SynthOptions o;
  o.mode = mode;
  const double d = kPi / 180;
  double yaw = 0;
  o.steer.push_back({0, 0, 1.3});
  for (int k = 1; k <= 8; ++k) {
    yaw += (k % 2 ? 1 : -1) * turn_deg * d * (k % 4 < 2 ? 1 : -1);
    o.steer.push_back({3.0 * k, yaw, 1.3});
  }
  o.seconds = 3.0 * static_cast<double>(o.steer.size());
  auto r = synthesize(db, o);
  Responsiveness out{std::string(synth_mode_name(mode)), turn_deg, 0, 0, 0};
  if (!r) {
    rep.response.push_back(out);
    return;
  }
  const Clip& c = r->clip;
  const double dt = c.frame_time();
  const int w = std::max(1, static_cast<int>(std::lround(1.0 / 3.0 / dt)));
  for (std::size_t i = 1; i < o.steer.size(); ++i) {
    const int a = static_cast<int>(std::lround(o.steer[i].time / dt));
    const int b = i + 1 < o.steer.size() ? static_cast<int>(std::lround(o.steer[i + 1].time / dt)) : c.num_frames();
    int k = a;
    for (; k < b; ++k) {
      const Vec3 m = c.translation(k, 0) - c.translation(std::max(0, k - w), 0);
      if (std::fabs(std::remainder(std::atan2(m.x, m.z) - o.steer[i].yaw, 2 * kPi)) < 20 * d) break;
    }
    const double delay = (k - a) * dt;
    out.delay_s += delay;
    out.delay_max_s = std::max(out.delay_max_s, delay);
    ++out.requests;
  }
  if (out.requests) out.delay_s /= out.requests;
  rep.response.push_back(out);
}

JoinStats joins_of(const std::string& mode, const std::vector<SynthReport>& reports) {
  JoinStats s;
  s.mode = mode;
  std::vector<double> v;
  double skate = 0;
  long long contact = 0;
  for (const SynthReport& r : reports) {
    for (const auto& t : r.transitions) v.push_back(t.discontinuity);
    skate += r.foot_skate_mean_cm * r.contact_frames;
    contact += r.contact_frames;
  }
  s.joins = static_cast<int>(v.size());
  s.p50 = percentile(v, 0.5);
  s.p90 = percentile(v, 0.9);
  s.p99 = percentile(v, 0.99);
  s.max = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  s.skate_cm = contact ? skate / static_cast<double>(contact) : 0;
  return s;
}
}  // namespace

// Long: the four sections one after another, each a few lines of driving synthesize().
Result<EvalReport> evaluate(const MotionDatabase& db, std::span<const Clip> held_out, const EvalOptions& o) {
  if (db.clips.empty()) return Error("evaluation: the database holds no clips");
  EvalReport rep;
  rep.held_out_clips = static_cast<int>(held_out.size());
  for (const Clip& c : held_out) rep.held_out_frames += c.num_frames();
  if (o.run_inbetween && !held_out.empty()) {
    auto s = evaluate_inbetweening(db, held_out, o.inbetween);
    if (!s) return s.error();
    rep.inbetween = std::move(s).value();
  }
  if (!held_out.empty()) {
    FootSkating f = foot_skating_ratio(db.skeleton, held_out);
    f.source = "held-out capture";
    rep.skating.push_back(f);
  }
  // Random walks, and the responsiveness scripts' outputs, for skating and joins.
  std::vector<SynthReport> walks;
  std::vector<Clip> walk_clips;
  for (int seed = 1; seed <= o.walks; ++seed) {
    SynthOptions so;
    so.seconds = o.walk_seconds;
    so.seed = static_cast<std::uint64_t>(seed);
    auto r = synthesize(db, so);
    if (!r) return r.error();
    walks.push_back(r->report);
    walk_clips.push_back(std::move(r->clip));
  }
  FootSkating fw = foot_skating_ratio(db.skeleton, walk_clips);
  fw.source = "random";
  rep.skating.push_back(fw);
  rep.joins.push_back(joins_of("random", walks));
  for (const SynthMode mode : {SynthMode::Steer, SynthMode::Match}) {
    for (const double t : o.turns) responsiveness(db, mode, t, rep);
    SynthOptions so;
    so.mode = mode;
    so.seconds = 30;
    const double d = kPi / 180;
    so.steer = {{0, 0, 1.3},        {3, 90 * d, 1.3},  {6, 180 * d, 1.3}, {9, 180 * d, 3.5},  {12, 0, 3.5},
                {15, -90 * d, 1.3}, {18, 45 * d, 1.3}, {21, 0, 3.5},      {24, 180 * d, 1.3}, {27, 0, 1.3}};
    auto r = synthesize(db, so);
    if (!r) return r.error();
    std::vector<Clip> one{r->clip};
    FootSkating fs = foot_skating_ratio(db.skeleton, one);
    fs.source = std::string(synth_mode_name(mode));
    rep.skating.push_back(fs);
    rep.joins.push_back(joins_of(std::string(synth_mode_name(mode)), {r->report}));
  }
  return rep;
}

nlohmann::json eval_to_json(const EvalReport& r) {
  nlohmann::json j;
  j["held_out"] = {{"clips", r.held_out_clips}, {"frames", r.held_out_frames}};
  j["inbetween"] = nlohmann::json::array();
  for (const auto& s : r.inbetween)
    j["inbetween"].push_back({{"method", s.method}, {"gap", s.gap}, {"windows", s.windows}, {"l2q", s.l2q}, {"l2p", s.l2p}, {"npss", s.npss}});
  j["foot_skating"] = nlohmann::json::array();
  for (const auto& s : r.skating) j["foot_skating"].push_back({{"source", s.source}, {"ratio", s.ratio}, {"foot_frames", s.foot_frames}});
  j["responsiveness"] = nlohmann::json::array();
  for (const auto& s : r.response)
    j["responsiveness"].push_back(
        {{"mode", s.mode}, {"turn_deg", s.turn_deg}, {"requests", s.requests}, {"delay_s", s.delay_s}, {"delay_max_s", s.delay_max_s}});
  j["joins"] = nlohmann::json::array();
  for (const auto& s : r.joins)
    j["joins"].push_back(
        {{"mode", s.mode}, {"joins", s.joins}, {"p50", s.p50}, {"p90", s.p90}, {"p99", s.p99}, {"max", s.max}, {"skate_cm_per_contact_frame", s.skate_cm}});
  return j;
}

namespace {
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* fmt, ...) {
  char line[256];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  out += line;
}
}  // namespace

std::string eval_to_text(const EvalReport& r) {
  std::string out;
#define add(...) appendf(out, __VA_ARGS__)
  add("held out: %d clips, %d frames\n", r.held_out_clips, r.held_out_frames);
  if (!r.inbetween.empty()) {
    std::vector<int> gaps;
    for (const auto& s : r.inbetween)
      if (std::find(gaps.begin(), gaps.end(), s.gap) == gaps.end()) gaps.push_back(s.gap);
    for (const char* metric : {"L2Q", "L2P", "NPSS"}) {
      add("in-betweening %s (LAFAN1; lower is better)\n  %-14s", metric, "gap (frames)");
      for (const int g : gaps) add(" %8d", g);
      add("\n");
      for (const char* m : {"zero-velocity", "interpolation", "graph", "matching"}) {
        add("  %-14s", m);
        for (const int g : gaps)
          for (const auto& s : r.inbetween)
            if (s.gap == g && s.method == m) add(" %8.4f", metric[2] == 'Q' ? s.l2q : metric[2] == 'P' ? s.l2p : s.npss);
        add("\n");
      }
    }
    add("  (%d windows per gap)\n", r.inbetween.front().windows);
  }
  add("foot skating ratio (below 5 cm in two frames, faster than 0.5 m/s):\n");
  for (const auto& s : r.skating) add("  %-16s %.4f of %lld foot-frames\n", s.source.c_str(), s.ratio, s.foot_frames);
  add("responsiveness (seconds until travel is within 20 degrees of a new heading):\n");
  for (const auto& s : r.response)
    add("  %-5s %3.0f deg: %.2f s mean, %.2f s worst over %d requests\n", s.mode.c_str(), s.turn_deg, s.delay_s, s.delay_max_s, s.requests);
  add("joins (discontinuity; 1.0 = the joined clips' own 1%% most abrupt) and locked-foot skate:\n");
  for (const auto& s : r.joins)
    add("  %-6s %5d joins: p50 %.2f p90 %.2f p99 %.2f max %.2f; skate %.2f cm per contact frame\n", s.mode.c_str(), s.joins, s.p50, s.p90, s.p99, s.max,
        s.skate_cm);
#undef add
  return out;
}

}  // namespace segue
