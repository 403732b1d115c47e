// segue.synth and the controllers stepped from Python (segue.Steering, segue.Matching): the
// library's synthesize(), Steering and Matching (synth/) with `segue synth`'s option names; the
// report is the dict of `segue synth --report`'s JSON.
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "common.h"
#include "segue/synth/inputs.h"
#include "segue/synth/matching.h"
#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"

namespace segue::python {
namespace {

// Named tuning values (SteerTuning, MatchTuning), set from a dict; an unknown key is an error
// naming the known ones.
void apply_tuning(const py::object& given, const std::map<std::string, double*>& fields, const char* what) {
  if (given.is_none()) return;
  for (auto [k, v] : given.cast<py::dict>()) {
    const std::string key = py::str(k);
    auto it = fields.find(key);
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
      raise(std::string(what) + ": no value '" + key + "' (known: " + known + ")");
    }
    const double x = v.cast<double>();
    if (!std::isfinite(x) || x < 0) raise(std::string(what) + "['" + key + "']: a finite number, at least 0");
    *it->second = x;
  }
}
std::map<std::string, double*> steer_fields(SteerTuning& t) {
  return {{"horizon", &t.horizon}, {"min_segment", &t.min_segment}, {"facing_weight", &t.facing_weight}, {"transition_weight", &t.transition_weight},
          {"hysteresis", &t.hysteresis}, {"response_half_life", &t.response_half_life}, {"max_correction", &t.max_correction}, {"correction_time", &t.correction_time}};
}
std::map<std::string, double*> match_fields(MatchTuning& t) {
  return {{"search_interval", &t.search_interval}, {"velocity_half_life", &t.velocity_half_life}, {"facing_half_life", &t.facing_half_life},
          {"continue_bias", &t.continue_bias}, {"ignore_surrounding", &t.ignore_surrounding}, {"end_margin", &t.end_margin},
          {"change_velocity", &t.change_velocity}, {"change_facing", &t.change_facing}, {"clamp_distance", &t.clamp_distance},
          {"max_correction", &t.max_correction}, {"correction_time", &t.correction_time}};
}

void set_blend(StreamOptions& o, const std::string& blend) {
  if (auto j = parse_join(blend, o); !j) raise("blend: " + j.error().message);
}

TagLimits limits_of(const std::vector<std::string>& tags, const std::map<std::string, double>& costs) {
  TagLimits l{tags, {}};
  for (const auto& [tag, v] : costs) {
    if (!(v > 0) || !std::isfinite(v)) raise("tag_costs['" + tag + "']: a positive factor");
    l.costs[tag] = v;
  }
  return l;
}

// A path: a built-in shape ("circle:2"), [[x, z], ...] points, or a dict as a --path file holds
// ({"points": ...}, {"catmull_rom": ...}, {"bezier": ...}).
std::vector<std::array<double, 2>> path_of(const py::object& p) {
  if (py::isinstance<py::str>(p)) return unwrap(path_shape(p.cast<std::string>()));
  nlohmann::json j = py::isinstance<py::dict>(p) ? to_json(p, "path") : nlohmann::json{{"points", to_json(p, "path")}};
  return unwrap(parse_path(j.dump(), "path"));
}
// A plan: [{"from_clip", "from_frame", "to_clip", "to_frame"}, ...] or {"transitions": [...]}.
std::vector<PlanStep> plan_of(const py::object& p) {
  nlohmann::json j = py::isinstance<py::dict>(p) ? to_json(p, "plan") : nlohmann::json{{"transitions", to_json(p, "plan")}};
  return unwrap(parse_plan(j.dump(), "plan"));
}
// A steering script: its text ("TIME DIRECTION_DEG SPEED" lines) or [(time, direction_deg, speed), ...].
std::vector<SynthOptions::SteerCommand> steer_of(const py::object& s) {
  if (py::isinstance<py::str>(s)) return unwrap(parse_steer_script(s.cast<std::string>(), "steer"));
  std::string text;
  for (py::handle row : s) {
    auto t = row.cast<py::sequence>();
    if (t.size() != 3) raise("steer: each command is (time, direction_deg, speed)");
    char line[128];
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>());
    text += line;
  }
  return unwrap(parse_steer_script(text, "steer"));
}

py::tuple synth(py::object db_object, std::optional<std::string> mode_name, std::optional<double> seconds, std::uint64_t seed, const std::string& clip, int frame,
                const py::object& plan, const py::object& path, const py::object& steer, const std::string& blend, double half_life, double threshold, bool fix_feet,
                double unlock_radius, double search_interval, double path_speed, double progress_weight, double lookahead, bool crop,
                const std::vector<std::string>& tags, const std::map<std::string, double>& tag_costs, const py::object& steering, const py::object& matching,
                double min_segment, double mean_segment, int beam, double search_step, double carrot, double path_correction, bool search_actions) {
  // The mode: given, or the one the inputs imply (plan, path, steer), as `segue synth` decides.
  std::string mode = mode_name.value_or("");
  if (mode.empty()) mode = !plan.is_none() ? "plan" : !path.is_none() ? "path" : !steer.is_none() ? "steer" : "random";
  SynthOptions o;
  auto named = synth_mode_from_name(mode);
  if (!named) raise("mode: " + named.error().message);
  o.mode = *named;
  const bool along = o.mode == SynthMode::Path || (o.mode == SynthMode::Match && !path.is_none());
  if (o.mode == SynthMode::Plan && plan.is_none()) raise("mode 'plan' needs plan=[{from_clip, from_frame, to_clip, to_frame}, ...]");
  if (o.mode == SynthMode::Path && path.is_none()) raise("mode 'path' needs path= (points [[x, z], ...] in metres, or a shape such as 'circle:2')");
  if (o.mode == SynthMode::Steer && steer.is_none()) raise("mode 'steer' needs steer= (commands [(time, direction_deg, speed), ...])");
  if (o.mode == SynthMode::Match && steer.is_none() == path.is_none()) raise("mode 'match' needs steer= or path=, one of them");
  if (!plan.is_none() && o.mode != SynthMode::Plan) raise("plan= is for mode 'plan', not '" + mode + "'");
  if (!path.is_none() && !along) raise("path= is for mode 'path' or 'match', not '" + mode + "'");
  if (!steer.is_none() && o.mode != SynthMode::Steer && o.mode != SynthMode::Match) raise("steer= is for mode 'steer' or 'match', not '" + mode + "'");
  set_blend(o, blend);
  o.clip = clip;
  o.start_frame = frame;
  o.seconds = seconds ? *seconds : along ? 0 : o.seconds;
  if (seconds && !(*seconds > 0 && *seconds <= kMaxSynthSeconds)) raise("seconds: in (0, " + std::to_string(static_cast<long long>(kMaxSynthSeconds)) + "]");
  o.seed = seed;
  o.half_life = half_life;
  o.min_probability = threshold;
  o.lock_feet = fix_feet;
  o.unlock_radius = unlock_radius;
  o.matching.search_interval = search_interval;
  o.path_speed = path_speed;
  o.progress_weight = progress_weight;
  o.lookahead = lookahead;
  o.crop = crop;
  o.limits = limits_of(tags, tag_costs);
  const auto within = [](double v, double lo, double hi, const char* name) {
    if (!(v >= lo && v <= hi)) raise(std::string(name) + ": from " + std::to_string(lo) + " to " + std::to_string(hi));
    return v;
  };
  o.min_segment = within(min_segment, 0, 60, "min_segment");
  o.mean_segment = within(mean_segment, 1e-3, 600, "mean_segment");
  o.beam = static_cast<int>(within(beam, 1, 1024, "beam"));
  o.step = within(search_step, 0.01, 10, "search_step");
  o.lookahead = within(lookahead, 0.1, 10, "lookahead");
  o.carrot = within(carrot, 0, 100, "carrot");
  o.path_correction = within(path_correction, 0, 3600, "path_correction");
  o.search_actions = search_actions;
  apply_tuning(steering, steer_fields(o.steering), "steering");
  apply_tuning(matching, match_fields(o.matching), "matching");
  if (!plan.is_none()) o.plan = plan_of(plan);
  if (!path.is_none()) o.path = path_of(path);
  if (!steer.is_none()) o.steer = steer_of(steer);
  std::shared_ptr<const MotionDatabase> db = database_contents(db_object);
  Result<SynthResult> r = Error("");
  {
    py::gil_scoped_release unlocked;
    r = synthesize(*db, o);
  }
  SynthResult s = unwrap(std::move(r));
  const std::string report = report_json(s.report, o, s.clip.frame_time());
  auto out = std::make_shared<Motion>();
  out->skeleton = db->skeleton;
  out->clip = std::move(s.clip);
  out->name = "synth_" + mode;
  out->source_rows = std::move(s.source_row);
  return py::make_tuple(out, from_json(nlohmann::json::parse(report)));
}

// A controller's output so far, frame by frame (each step appends one), as a Clip. Kept in blocks
// of kBlock frames: a growing array would copy (and fault in afresh) everything recorded at each
// doubling, and a page fault costs ~9 us on this machine.
struct Recording {
  static constexpr std::size_t kBlock = 4096;
  Skeleton skeleton;
  double frame_time = 1.0 / 30;
  std::vector<std::vector<Quat>> rotations;
  std::vector<std::vector<Vec3>> translations;
  std::vector<int> rows;
  void add(const MotionStream& s) {
    if (rows.size() % kBlock == 0) {
      rotations.emplace_back().reserve(kBlock * s.rotations().size());
      translations.emplace_back().reserve(kBlock * s.translations().size());
    }
    rotations.back().insert(rotations.back().end(), s.rotations().begin(), s.rotations().end());
    translations.back().insert(translations.back().end(), s.translations().begin(), s.translations().end());
    rows.push_back(s.row());
  }
  MotionPtr clip(const std::string& name) const {
    const int J = skeleton.num_joints(), F = static_cast<int>(rows.size());
    auto m = std::make_shared<Motion>();
    m->skeleton = skeleton;
    m->clip = Clip(J, F, frame_time);
    for (int f = 0; f < F; ++f) {
      const std::size_t b = static_cast<std::size_t>(f) / kBlock, at = (static_cast<std::size_t>(f) % kBlock) * static_cast<std::size_t>(J);
      for (int j = 0; j < J; ++j) {
        m->clip.rotation(f, j) = rotations[b][at + static_cast<std::size_t>(j)];
        m->clip.translation(f, j) = translations[b][at + static_cast<std::size_t>(j)];
      }
    }
    m->name = name;
    m->source_rows = rows;
    return m;
  }
};

py::array_t<double> pose_rotations(const MotionStream& s) {
  py::array_t<double> a({static_cast<py::ssize_t>(s.rotations().size()), py::ssize_t{4}});
  std::memcpy(a.mutable_data(), s.rotations().data(), s.rotations().size() * sizeof(Quat));
  return a;
}
py::array_t<double> pose_translations(const MotionStream& s) {
  py::array_t<double> a({static_cast<py::ssize_t>(s.translations().size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), s.translations().data(), s.translations().size() * sizeof(Vec3));
  return a;
}

// One controller as Python steps it: the database's contents it runs on (kept alive here), the
// controller, and what it has played when recording.
template <typename Controller>
struct Stepper {
  using ControllerType = Controller;
  std::shared_ptr<const MotionDatabase> db;
  std::optional<Controller> c;
  bool record = false;
  Recording rec;
  double step_seconds = 0;  // the C++ steps' wall time, summed (the Python overhead is the rest)
  long long steps = 0;
  void step(double yaw, double speed) {
    if (!std::isfinite(yaw) || !(speed >= 0 && speed <= 20)) raise("step: yaw in radians (finite) and speed in [0, 20] m/s");
    const auto t0 = std::chrono::steady_clock::now();
    c->step(SteerInput{yaw, speed});
    step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++steps;
    if (record) rec.add(c->stream());
  }
  void start() {
    rec.skeleton = db->skeleton;
    rec.frame_time = db->clips.empty() ? 1.0 / 30 : db->clips.front().frame_time();
    if (record) rec.add(c->stream());
  }
};
using SteerStepper = Stepper<Steering>;
using MatchStepper = Stepper<Matching>;

// A controller on `db` from its options (those both kinds take set here), started and recording
// its first frame when asked.
template <typename S, typename Options>
std::shared_ptr<S> start_stepper(py::object db, Options& o, const std::string& clip, int frame, bool fix_feet, double half_life, bool record) {
  auto s = std::make_shared<S>();
  s->db = database_contents(db);
  o.clip = clip;
  o.start_frame = frame;
  o.lock_feet = fix_feet;
  o.half_life = half_life;
  s->record = record;
  s->c.emplace(unwrap(S::ControllerType::create(*s->db, o)));
  s->start();
  return s;
}

template <typename S>
void bind_stepper_common(py::class_<S, std::shared_ptr<S>>& cls) {
  cls.def("step", &S::step, py::arg("yaw") = 0.0, py::arg("speed") = 1.3,
          "Advance one frame toward travelling along `yaw` (radians; 0 = +Z, pi/2 = +X) at `speed` m/s.")
      .def_property_readonly("frames", [](const S& s) { return s.c->frames(); }, "Frames produced so far (the start counts).")
      .def_property_readonly("row", [](const S& s) { return s.c->stream().row(); }, "The database row playing now.")
      .def_property_readonly("rotations", [](const S& s) { return pose_rotations(s.c->stream()); }, "This frame's local rotations, joints x 4 (a copy).")
      .def_property_readonly("translations", [](const S& s) { return pose_translations(s.c->stream()); }, "This frame's local translations, joints x 3 (a copy).")
      .def_property_readonly("root_position", [](const S& s) {
        const Vec3 p = s.c->stream().translations()[0];
        return py::make_tuple(p.x, p.y, p.z);
      }, "This frame's root position (x, y, z) in the database's length unit.")
      .def_property_readonly("ground", [](const S& s) {
        const Ground g = s.c->stream().ground();
        return py::make_tuple(g.x, g.z, g.yaw);
      }, "Where the root stands on the ground now: (x, z, yaw).")
      .def_readonly("steps", &S::steps)
      .def_readonly("step_seconds", &S::step_seconds, "Wall time of the C++ steps so far, seconds.")
      .def("clip", [](const S& s) {
        if (!s.record) raise("clip(): the controller was made without record=True");
        return s.rec.clip("steered");
      }, "Everything played so far as a Clip, with source_rows (made with record=True; recording costs ~1.2 KB per frame).");
}
}  // namespace

void bind_synth(py::module_& m) {
  m.def("synth", &synth, py::arg("db"), py::kw_only(), py::arg("mode") = py::none(), py::arg("seconds") = py::none(), py::arg("seed") = 1, py::arg("clip") = "",
        py::arg("frame") = 0, py::arg("plan") = py::none(), py::arg("path") = py::none(), py::arg("steer") = py::none(), py::arg("blend") = "inertialize",
        py::arg("half_life") = SynthOptions{}.half_life, py::arg("threshold") = 0.0, py::arg("fix_feet") = false, py::arg("unlock_radius") = SynthOptions{}.unlock_radius,
        py::arg("search_interval") = MatchTuning{}.search_interval, py::arg("path_speed") = SynthOptions{}.path_speed,
        py::arg("progress_weight") = SynthOptions{}.progress_weight, py::arg("lookahead") = SynthOptions{}.lookahead, py::arg("crop") = true,
        py::arg("tags") = std::vector<std::string>{}, py::arg("tag_costs") = std::map<std::string, double>{}, py::arg("steering") = py::none(),
        py::arg("matching") = py::none(), py::arg("min_segment") = SynthOptions{}.min_segment, py::arg("mean_segment") = SynthOptions{}.mean_segment,
        py::arg("beam") = SynthOptions{}.beam, py::arg("search_step") = SynthOptions{}.step, py::arg("carrot") = SynthOptions{}.carrot,
        py::arg("path_correction") = SynthOptions{}.path_correction, py::arg("search_actions") = SynthOptions{}.search_actions,
        "Synthesize motion from a Database (as `segue synth`): mode random (a random walk), base (one clip), plan (chosen transitions: plan=), "
        "path (follow path=), steer (steer= commands, by the graph) or match (motion matching, by steer= or path=); default: the mode the inputs imply, "
        "else random. seconds: the length (path: as long as it needs). Random walks: min_segment and mean_segment seconds between jumps. Paths: the beam "
        "search's beam, search_step and lookahead (seconds), carrot (metres) and path_correction (degrees per second), search_actions. Returns (clip, report), the report being `segue synth --report`'s JSON as a dict.");

  py::class_<SteerStepper, std::shared_ptr<SteerStepper>> steering(m, "Steering",
      "Real-time steering by the motion graph (synth/steering.h): each step() takes a travel direction and speed and plays one frame, jumping along "
      "transitions whose next second of root motion follows the request better.");
  steering.def(py::init([](py::object db, const std::string& clip, int frame, bool fix_feet, const std::string& blend, double half_life, double threshold,
                           const std::vector<std::string>& tags, const std::map<std::string, double>& tag_costs, bool record, const py::object& tuning) {
    SteerOptions o;
    set_blend(o, blend);
    o.min_probability = threshold;
    o.limits = limits_of(tags, tag_costs);
    apply_tuning(tuning, steer_fields(o), "tuning");
    return start_stepper<SteerStepper>(db, o, clip, frame, fix_feet, half_life, record);
  }), py::arg("db"), py::kw_only(), py::arg("clip") = "", py::arg("frame") = 0, py::arg("fix_feet") = false, py::arg("blend") = "inertialize",
      py::arg("half_life") = StreamOptions{}.half_life, py::arg("threshold") = 0.0, py::arg("tags") = std::vector<std::string>{},
      py::arg("tag_costs") = std::map<std::string, double>{}, py::arg("record") = false, py::arg("tuning") = py::none());
  bind_stepper_common(steering);
  steering.def_property_readonly("jumps", [](const SteerStepper& s) {
    py::list out;
    for (const Steering::Jump& j : s.c->jumps()) out.append(py::dict(py::arg("output_frame") = j.output_frame, py::arg("from_row") = j.from, py::arg("to_row") = j.to, py::arg("probability") = j.probability));
    return out;
  }, "Transitions taken so far.");

  py::class_<MatchStepper, std::shared_ptr<MatchStepper>> matching(m, "Matching",
      "Motion matching (synth/matching.h, after Holden et al.'s Learned Motion Matching): every search_interval seconds the frame whose features "
      "(future trajectory, feet, hips) best match the request and the current pose is searched, exactly, and played on from.");
  matching.def(py::init([](py::object db, const std::string& clip, int frame, bool fix_feet, double half_life, const std::vector<std::string>& tags, bool record,
                           const py::object& tuning) {
    MatchOptions o;
    o.limits = limits_of(tags, {});
    apply_tuning(tuning, match_fields(o), "tuning");
    return start_stepper<MatchStepper>(db, o, clip, frame, fix_feet, half_life, record);
  }), py::arg("db"), py::kw_only(), py::arg("clip") = "", py::arg("frame") = 0, py::arg("fix_feet") = false, py::arg("half_life") = StreamOptions{}.half_life,
      py::arg("tags") = std::vector<std::string>{}, py::arg("record") = false, py::arg("tuning") = py::none());
  bind_stepper_common(matching);
  matching.def_property_readonly("searches", [](const MatchStepper& s) { return s.c->searches(); })
      .def_property_readonly("query_us_mean", [](const MatchStepper& s) { return s.c->query_us_mean(); }, "Mean wall time of a search, micro-seconds.")
      .def_property_readonly("switches", [](const MatchStepper& s) {
        py::list out;
        for (const Matching::Switch& w : s.c->switches())
          out.append(py::dict(py::arg("output_frame") = w.output_frame, py::arg("from_row") = w.from, py::arg("to_row") = w.to, py::arg("cost_before") = w.cost_before,
                              py::arg("cost_after") = w.cost_after));
        return out;
      }, "Jumps the searches made so far.");
}

}  // namespace segue::python
