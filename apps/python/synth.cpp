// segue.synth and the controllers stepped from Python (segue.Steering, segue.Matching): the
// library's synthesize(), Steering and Matching (synth/) with `segue synth`'s option names; the
// report is the dict of `segue synth --report`'s JSON.
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "common.h"
#include "segue/eval/evaluation.h"
#include "output.h"
#include "segue/synth/inputs.h"
#include "segue/synth/matching.h"
#include "segue/synth/options.h"
#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"

namespace segue::python {
namespace {

// A dict of named tuning values (None: the defaults), through the library's mapping.
void apply_steer_tuning(const py::object& given, SteerTuning& t) {
  if (!given.is_none()) check(steer_tuning_from_json(to_json(given, "tuning"), t, "tuning"));
}
void apply_match_tuning(const py::object& given, MatchTuning& t) {
  if (!given.is_none()) check(match_tuning_from_json(to_json(given, "tuning"), t, "tuning"));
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

// segue.synth(db, **options): the keyword arguments are synthesis options' JSON keys
// (synth/options.h), read and checked by the library as `segue synth --config` is.
// `skeleton` and `character` are not synthesis options: they say what the result is retargeted
// onto, as `segue synth --skeleton/--character` (default: the database's rig, DatabaseInfo::rig).
py::tuple synth(py::object db_object, const py::kwargs& kw) {
  py::dict options;
  std::string skeleton, character;
  for (const auto& [k, v] : kw) {
    const std::string key = py::str(k);
    if ((key == "skeleton" || key == "character") && !v.is_none()) {
      if (!py::isinstance<py::str>(v)) raise(key + ": a skeleton definition or file name (str)");
      (key == "skeleton" ? skeleton : character) = v.cast<std::string>();
    } else if (key != "skeleton" && key != "character") {
      options[k] = v;
    }
  }
  SynthOptions o;
  check(synth_options_from_json(to_json(options, "options"), o, "options"));
  check(o.validate());
  std::shared_ptr<const MotionDatabase> db = database_contents(db_object);
  Result<SynthResult> r = Error("");
  {
    py::gil_scoped_release unlocked;
    r = synthesize(*db, o);
  }
  SynthResult s = unwrap(std::move(r));
  auto out = std::make_shared<Motion>();
  out->name = "synth_" + std::string(synth_mode_name(o.mode));
  out->source_rows = std::move(s.source_row);
  nlohmann::json report = report_to_json(s.report, o, s.clip.frame_time());
  report["inputs"]["database"] = py::str(py::hasattr(db_object, "path") ? db_object.attr("path") : py::module_::import("os").attr("fspath")(db_object));
  const cli::OutputTarget target{skeleton, character, "blender", o.lock_feet, db->info.rig, db->info.rig_clip};
  Result<cli::PreparedOutput> p = Error("");
  {
    py::gil_scoped_release unlocked;
    p = cli::prepare_output(db->skeleton, s.clip, target, false, out->warnings);
  }
  cli::PreparedOutput prepared = unwrap(std::move(p));
  out->skeleton = std::move(prepared.skeleton);
  out->clip = std::move(prepared.clip);
  return py::make_tuple(out, from_json(report));
}

// A controller's output so far, frame by frame (each step appends one), as a Clip. Kept in blocks
// of kBlock frames: a growing array would copy (and fault in afresh) everything recorded at each
// doubling, and page faults cost microseconds in a virtual machine.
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
  }
};
using SteerStepper = Stepper<Steering>;
using MatchStepper = Stepper<Matching>;

// A controller on `db` from its options (those both kinds take set here), started. The start pose
// is not a frame of the recording: after N steps, frames is N and clip() holds N frames.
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
void bind_stepper_common(py::class_<S, std::shared_ptr<S>>& cls, const char* name) {
  cls.def("step", &S::step, py::arg("yaw") = 0.0, py::arg("speed") = 1.3,
          "Advance one frame toward travelling along `yaw` (radians; 0 = +Z, pi/2 = +X) at `speed` m/s.")
      .def_property_readonly(
          "frames", [](const S& s) { return s.steps; }, "Frames produced so far: one per step (the start pose is not one); clip() holds as many.")
      .def_property_readonly(
          "row", [](const S& s) { return s.c->stream().row(); }, "The database row playing now.")
      .def_property_readonly(
          "rotations", [](const S& s) { return pose_rotations(s.c->stream()); }, "This frame's local rotations, joints x 4 (a copy).")
      .def_property_readonly(
          "translations", [](const S& s) { return pose_translations(s.c->stream()); }, "This frame's local translations, joints x 3 (a copy).")
      .def_property_readonly(
          "root_position",
          [](const S& s) {
            const Vec3 p = s.c->stream().translations()[0];
            return py::make_tuple(p.x, p.y, p.z);
          },
          "This frame's root position (x, y, z) in the database's length unit.")
      .def_property_readonly(
          "ground",
          [](const S& s) {
            const Ground g = s.c->stream().ground();
            return py::make_tuple(g.x, g.z, g.yaw);
          },
          "Where the root stands on the ground now: (x, z, yaw): x and z in the database's length unit, yaw the facing in radians (0 = +Z, pi/2 = +X).")
      .def_readonly("steps", &S::steps, "step() calls so far.")
      .def_readonly("step_seconds", &S::step_seconds, "Wall time of the C++ steps so far, seconds.")
      .def(
          "clip",
          [name](const S& s) {
            if (!s.record) raise("clip(): the controller was made without record=True");
            return s.rec.clip(name);
          },
          "Everything played so far as a Clip, with source_rows (made with record=True; recording costs ~1.2 KB per frame).");
}
}  // namespace

// Long: the module's synthesis functions and the two controller classes, each a def with its
// docstring (split, the docstrings would be far from what they document).
void bind_synth(py::module_& m) {
  m.def("synth", &synth, py::arg("db"),
        "Synthesize motion from a Database (as `segue synth`): mode random (a random walk), base (one clip), plan (chosen transitions: plan=), "
        "path (follow path=), steer (steer= commands, by the graph) or match (motion matching, by steer= or path=); default: the mode the inputs imply, "
        "else random. seconds: the length (path: as long as it needs). Random walks: min_segment and mean_segment seconds between jumps. Paths: the beam "
        "search's beam, search_step and lookahead (seconds), carrot (metres) and path_correction (degrees per second), search_actions. The keywords are "
        "`segue synth --config`'s keys; segue.synth_options() lists every one with its default. None leaves a key at its default. Returns (clip, report), "
        "the report being `segue synth --report`'s JSON as a dict. "
        "skeleton= or character= retarget the clip as `segue synth --skeleton/--character` do; by default it is on the rig the database's clips came "
        "from when they share one (Database.info['rig']), else on the database's skeleton (skeleton='humanoid' for that).");
  m.def(
      "evaluate",
      [](py::object db, const std::vector<std::string>& held_out, const std::vector<int>& gaps, int walks, bool inbetween) {
        const auto contents = database_contents(db);
        const std::vector<Clip> clips = unwrap(load_held_out(*contents, held_out));
        EvalOptions o;
        o.inbetween.gaps = gaps;
        o.walks = walks;
        o.run_inbetween = inbetween;
        const EvalReport r = [&] {
          py::gil_scoped_release nogil;
          return unwrap(evaluate(*contents, clips, o));
        }();
        return from_json(eval_to_json(r));
      },
      py::arg("db"), py::arg("held_out"), py::arg("gaps") = std::vector<int>{5, 15, 30, 45}, py::arg("walks") = 10, py::arg("inbetween") = true,
      "Published metrics on clips the database was not built from, as `segue eval` (docs/evaluation.md): held_out is a list of motion files. Returns a "
      "dict: inbetween (LAFAN1 L2Q, L2P, NPSS per method and gap), foot_skating, responsiveness, joins.");
  m.def(
      "synth_options", [] { return from_json(synth_options_to_json(SynthOptions{})); },
      "Every option segue.synth takes (and `segue synth --config` reads), with its default, as a dict.");

  py::class_<SteerStepper, std::shared_ptr<SteerStepper>> steering(
      m, "Steering",
      "Real-time steering by the motion graph (synth/steering.h): each step() takes a travel direction and speed and plays one frame, jumping along "
      "transitions whose next second of root motion follows the request better.");
  steering.def(py::init([](py::object db, const std::string& clip, int frame, bool fix_feet, const std::string& blend, double half_life, double threshold,
                           const std::vector<std::string>& tags, const std::map<std::string, double>& tag_costs, bool record, const py::object& tuning) {
                 SteerOptions o;
                 set_blend(o, blend);
                 o.min_probability = threshold;
                 o.limits = limits_of(tags, tag_costs);
                 apply_steer_tuning(tuning, o);
                 return start_stepper<SteerStepper>(db, o, clip, frame, fix_feet, half_life, record);
               }),
               py::arg("db"), py::kw_only(), py::arg("clip") = "", py::arg("frame") = 0, py::arg("fix_feet") = true, py::arg("blend") = "inertialize",
               py::arg("half_life") = StreamOptions{}.half_life, py::arg("threshold") = 0.0, py::arg("tags") = std::vector<std::string>{},
               py::arg("tag_costs") = std::map<std::string, double>{}, py::arg("record") = false, py::arg("tuning") = py::none());
  bind_stepper_common(steering, "steered");
  steering.def_property_readonly(
      "jumps",
      [](const SteerStepper& s) {
        py::list out;
        for (const Steering::Jump& j : s.c->jumps())
          out.append(py::dict(py::arg("output_frame") = j.output_frame, py::arg("from_row") = j.from, py::arg("to_row") = j.to,
                              py::arg("probability") = j.probability));
        return out;
      },
      "Transitions taken so far.");

  py::class_<MatchStepper, std::shared_ptr<MatchStepper>> matching(
      m, "Matching",
      "Motion matching (synth/matching.h, after Holden et al.'s Learned Motion Matching): every search_interval seconds the frame whose features "
      "(future trajectory, feet, hips) best match the request and the current pose is searched, exactly, and played on from.");
  matching.def(py::init([](py::object db, const std::string& clip, int frame, bool fix_feet, double half_life, const std::vector<std::string>& tags,
                           bool record, const py::object& tuning) {
                 MatchOptions o;
                 o.limits = limits_of(tags, {});
                 apply_match_tuning(tuning, o);
                 return start_stepper<MatchStepper>(db, o, clip, frame, fix_feet, half_life, record);
               }),
               py::arg("db"), py::kw_only(), py::arg("clip") = "", py::arg("frame") = 0, py::arg("fix_feet") = true,
               py::arg("half_life") = StreamOptions{}.half_life, py::arg("tags") = std::vector<std::string>{}, py::arg("record") = false,
               py::arg("tuning") = py::none());
  bind_stepper_common(matching, "matched");
  matching
      .def_property_readonly(
          "searches", [](const MatchStepper& s) { return s.c->searches(); },
          "Database searches so far (every search_interval, and when the request changes sharply).")
      .def_property_readonly(
          "query_us_mean", [](const MatchStepper& s) { return s.c->query_us_mean(); }, "Mean wall time of a search, micro-seconds.")
      .def_property_readonly(
          "switches",
          [](const MatchStepper& s) {
            py::list out;
            for (const Matching::Switch& w : s.c->switches())
              out.append(py::dict(py::arg("output_frame") = w.output_frame, py::arg("from_row") = w.from, py::arg("to_row") = w.to,
                                  py::arg("cost_before") = w.cost_before, py::arg("cost_after") = w.cost_after));
            return out;
          },
          "Jumps the searches made so far.");
}

}  // namespace segue::python
