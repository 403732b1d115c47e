// segue view: opening files, database work on a worker thread, synthesis, choosing transitions,
// following a sketch, steering (app.h).
#include "app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/clip/heading.h"
#include "segue/clip/units.h"
#include "segue/database/actions.h"
#include "segue/database/plots.h"
#include "segue/base/text.h"
#include "segue/io/blender.h"
#include "segue/io/bvh.h"
#include "segue/io/gltf.h"
#include "segue/io/load.h"
#include "segue/io/motion.h"
#include "segue/math/euler.h"
#include "segue/retarget/retarget.h"
#include "segue/sample/locomotion.h"
#include "segue/synth/ground.h"
#include "segue/synth/options.h"
#include "segue/synth/spline.h"
#include "segue/view/image.h"
#include "segue/view/offscreen.h"

namespace segue::viewer {

void fail(App& a, const std::string& message) {
  a.error = message;
  std::fprintf(stderr, "segue view: %s\n", message.c_str());
}

double duration_of(const App& a) {
  double d = 0;
  for (const Character& c : a.chars) d = std::max(d, c.clip.duration());
  return d;
}

// Opened files side by side (or overlaid); synthesized and steered motion stays where it was
// made, so it lines up with a sketched path.
void relayout(App& a) {
  std::vector<Character*> files;
  for (std::size_t i = 0; i < a.chars.size(); ++i) {
    a.chars[i].offset = {};
    if (a.sources[i].rfind("synth:", 0) != 0 && a.sources[i] != "steer" && a.sources[i] != "convert" && a.sources[i] != "crowd") files.push_back(&a.chars[i]);
  }
  if (!a.side_by_side || files.size() < 2) return;
  arrange_side_by_side(std::span<Character* const>(files));  // in place: each open copied every clip
}

void add_character(App& a, Character c, const std::string& source) {
  c.color = character_color(static_cast<int>(a.chars.size()));
  a.chars.push_back(std::move(c));
  a.sources.push_back(source);
  relayout(a);
  a.sel = static_cast<int>(a.chars.size()) - 1;
  a.cam = initial_camera(a.chars, a.cam.mode, a.chars.back().frame_at(a.time));
}

void replace_character(App& a, int index, Character c, const std::string& source) {
  if (index < 0 || index >= static_cast<int>(a.chars.size())) {
    add_character(a, std::move(c), source);
    return;
  }
  c.color = a.chars[index].color;
  a.chars[index] = std::move(c);
  a.sources[index] = source;
  relayout(a);
}

bool open_database(App& a, const std::string& path) {
  auto db = load_database(path);
  if (!db) {
    fail(a, db.error().to_string());
    return false;
  }
  a.db = std::move(db).value();
  a.stream_retarget.reset();
  a.db_path = path;
  std::snprintf(a.db_out, sizeof a.db_out, "%s", path.c_str());  // Build rewrites it, Add adds to it
  a.show_database = true;
  a.status = "opened database " + path + ": " + std::to_string(a.db->clips.size()) + " clips, " + std::to_string(a.db->transitions.size()) + " transitions";
  if (a.chars.empty() && !a.db->clips.empty()) {
    // Nothing else open: a character on the ground at once, playing the clip a walk starts in,
    // with its options at the playhead (the first screen showed sky and two panels).
    const DatabaseRows rows(*a.db);
    const int row = rows.start_near_speed(kWalkingSpeed, [&](int r) { return rows.in_scc(r) && !rows.excluded(r); });
    if (row >= 0) {
      a.base_clip = rows.clip_of(row);
      SynthOptions o = synth_options(a);
      o.mode = SynthMode::Base;
      o.clip = a.db->info.clips[static_cast<std::size_t>(a.base_clip)];
      o.start_frame = rows.frame(row);
      o.seconds = kMaxSynthSeconds;
      if (run_synthesis(a, o, "base motion " + o.clip))
        a.status = "opened " + fs::path(path).filename().string() + ": playing " + o.clip +
            ". Next: pick an option at the playhead, Random walk (right), or Steer (top left)";
    }
  }
  return true;
}

// The canonical skeleton's joints and their default weights, once.
void ensure_build_weights(App& a) {
  if (!a.weight_names.empty()) return;
  if (auto d = find_definition("humanoid")) {
    for (const auto& j : d->joints) {
      a.weight_names.push_back(j.name);
      a.weights.push_back(static_cast<float>(j.weight));
    }
  }
}

// Builds (or adds to) a database from the opened files on a worker thread; the panel shows
// progress and opens the result when done.
void start_database_work(App& a, bool add) {
  if (a.worker.joinable()) return;
  std::vector<std::string> files;
  for (const auto& src : a.sources)
    if (src.rfind("synth:", 0) != 0 && src != "steer" && src != "convert" && src != "crowd") files.push_back(src);
  if (files.empty()) {
    fail(a, "open some motion files first: the database is built from them");
    return;
  }
  a.work_db = add && !a.db_path.empty() ? a.db_path : std::string(a.db_out);
  a.work_label = (add ? "adding " : "building ") + std::to_string(files.size()) + " clips";
  a.work_error.clear();
  a.work_fraction = 0;
  a.work_done = false;
  ensure_build_weights(a);
  DatabaseOptions opts;
  opts.transitions.min_probability = a.build_threshold;
  if (a.build_sigma > 0) opts.transitions.sigma = a.build_sigma;  // 0 in the panel: from the data
  opts.weights.nu = a.build_nu;
  opts.weights.height = a.build_height;
  for (float w : a.weights) opts.weights.joint.push_back(w);
  if (auto s = opts.validate(); !s) {  // the one check the CLI and the stored parameters use too
    fail(a, "build options: " + s.error().message);
    return;
  }
  a.worker = std::thread([&a, files, add, opts] {
    DatabaseOptions o = opts;
    o.progress = [&a](const char*, long long done, long long total) {
      if (total > 0) a.work_fraction = static_cast<double>(done) / static_cast<double>(total);
    };
    auto r = add ? add_to_database(a.work_db, files, o) : build_database(a.work_db, files, o);
    if (!r) a.work_error = r.error().to_string();
    a.work_done = true;
  });
}

void poll_database_work(App& a) {
  if (!a.worker.joinable() || !a.work_done) return;
  a.worker.join();
  if (!a.work_error.empty())
    fail(a, a.work_error);
  else
    open_database(a, a.work_db);
}

bool open_file(App& a, const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".db" || ext == ".sqlite") return open_database(a, path);
  // Characters (.fbx, .glb, .gltf) come with their meshes; with a character chosen (--character,
  // the "character" action) every motion is retargeted onto it and drawn with its body.
  auto m = cli::load_character(path);
  if (!m) {
    fail(a, m.error().to_string());
    return false;
  }
  const std::string name = fs::path(path).stem().string();
  if (a.character) {
    std::vector<std::string> warnings;
    auto r = cli::retarget_onto_character(m->skeleton, m->clip, path, a.character_path, *a.character, RetargetOptions{}, warnings);
    if (!r) {
      fail(a, r.error().to_string());
      return false;
    }
    add_character(a, Character::make(name, std::move(r->skeleton), std::move(r->clip), {0.90f, 0.45f, 0.20f, 1}, a.character->meshes), path);
  } else {
    add_character(a, Character::make(name, std::move(m->skeleton), std::move(m->clip), {0.90f, 0.45f, 0.20f, 1}, std::move(m->meshes)), path);
  }
  a.status = "opened " + path;
  a.error.clear();
  return true;
}

bool choose_character(App& a, const std::string& path) {
  if (path.empty() || path == "none") {
    a.character.reset();
    a.character_path.clear();
    a.stream_retarget.reset();
    a.status = "motions on their own skeletons";
    return true;
  }
  auto c = cli::load_character(path);
  if (!c) {
    fail(a, c.error().to_string());
    return false;
  }
  const std::string notice = cli::character_notice(*c, path);
  a.character = std::move(c).value();
  a.character_path = path;
  a.stream_retarget.reset();
  a.status = notice.empty() ? "character " + path + ": motions opened from now on are retargeted onto it" : notice;
  return true;
}

bool open_samples(App& a) {
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec) / ("segue-samples-" + std::to_string(::getuid()));
  fs::create_directories(dir, ec);
  if (ec) return fail(a, "cannot create " + dir.string() + ": " + ec.message()), false;
  const Skeleton skel = sample_humanoid();
  bool ok = true;
  for (const auto& spec : builtin_sample_specs()) {
    const std::string path = (dir / (spec.name + ".bvh")).string();
    if (auto s = save_bvh(bvh_from_motion(skel, generate_locomotion(skel, spec, 30)), path); !s) return fail(a, s.error().to_string()), false;
    ok = open_file(a, path) && ok;
  }
  a.status = "opened the sample motions from " + dir.string() + " (segue sample writes them too); press space to play";
  return ok;
}

// The panels' values as synthesis options' JSON keys (synth/options.h), through the library's
// one mapping, as `segue synth --config` reads them; the widgets keep every value in range.
SynthOptions synth_options(const App& a) {
  nlohmann::json j = {{"seconds", a.seconds},     {"seed", a.seed},
                      {"threshold", a.threshold}, {"blend", a.join == 0 ? std::string("inertialize") : "frames:" + std::to_string(a.in_between)},
                      {"half_life", a.half_life}, {"fix_feet", a.fix_feet},
                      {"crop", a.crop},           {"tags", nlohmann::json::array()}};
  std::stringstream tags(a.tags_text);
  for (std::string t; std::getline(tags, t, ',');) {
    t.erase(0, t.find_first_not_of(' '));
    t.erase(t.find_last_not_of(' ') + 1);
    if (!t.empty()) j["tags"].push_back(t);
  }
  SynthOptions o;
  const Status s = synth_options_from_json(j, o, "the viewer's synthesis panel");
  SEGUE_ASSERT(s.ok(), "the viewer's synthesis values are keys of synth/options.h");
  return o;
}

// The retargeter of streamed frames onto the chosen character (made once per database and
// character, from the database's first clip), or null without a character or when the database's
// skeleton does not map onto it (the status says so; the stream is then drawn on its own skeleton).
const cli::FrameRetargeter* stream_retargeter(App& a) {
  if (!a.character || !a.db) return nullptr;
  if (!a.stream_retarget) {
    auto r = cli::FrameRetargeter::make(a.db->skeleton, a.db->clips.front(), a.character_path, *a.character);
    if (!r) {
      a.status += " (not on " + a.character_path + ": " + r.error().message + ")";
      return nullptr;
    }
    a.stream_retarget.emplace(std::move(r).value());
  }
  return &*a.stream_retarget;
}

// A streamed frame (database skeleton and units) as a character draws it, in metres (`unit`:
// the character's source_metres_per_unit): onto the chosen character when there is one.
Clip streamed_frame(App& a, Clip one, double unit) {
  if (const cli::FrameRetargeter* r = stream_retargeter(a)) {
    if (auto on = (*r)(one)) one = std::move(on).value();
  }
  clip_scale(one, unit);
  return one;
}

// The first frame of a stream as a new character: on the chosen character, with its meshes.
Character streamed_character(App& a, const std::string& name, Clip one) {
  if (const cli::FrameRetargeter* r = stream_retargeter(a)) {
    if (auto on = (*r)(one)) return Character::make(name, r->target(), std::move(on).value(), {0.90f, 0.45f, 0.20f, 1}, a.character->meshes);
  }
  return Character::make(name, a.db->skeleton, std::move(one));
}

// A motion as the viewer draws it: retargeted onto the chosen character (--character, the
// "character" action) with its meshes when there is one, else on its own skeleton.
Character on_chosen_character(App& a, const std::string& name, const Skeleton& skeleton, Clip clip) {
  if (a.character) {
    std::vector<std::string> warnings;
    auto r = cli::retarget_onto_character(skeleton, clip, name, a.character_path, *a.character, RetargetOptions{}, warnings);
    if (r) return Character::make(name, std::move(r->skeleton), std::move(r->clip), {0.90f, 0.45f, 0.20f, 1}, a.character->meshes);
    a.status += " (not on " + a.character_path + ": " + r.error().message + ")";
  }
  return Character::make(name, skeleton, std::move(clip));
}

bool run_synthesis(App& a, const SynthOptions& o, const std::string& label) {
  if (!a.db) {
    fail(a, "open a motion database first");
    return false;
  }
  auto r = synthesize(*a.db, o);
  if (!r) {
    fail(a, r.error().to_string());
    return false;
  }
  a.synth_rows = r->source_row;
  char msg[256];
  std::snprintf(msg, sizeof msg, "%s: %d frames, %zu transitions, discontinuity max %.2f, foot skate %.2f cm/frame%s", label.c_str(), r->clip.num_frames(),
                r->report.transitions.size(), r->report.discontinuity_max, r->report.foot_skate_mean_cm,
                o.mode == SynthMode::Path ? (", path RMS " + std::to_string(r->report.path_rms_m).substr(0, 5) + " m").c_str() : "");
  a.status = msg;
  a.error.clear();
  replace_character(a, a.synth_index, on_chosen_character(a, "synthesized", a.db->skeleton, std::move(r->clip)), "synth:" + label);
  a.synth_index = a.synth_index >= 0 ? a.synth_index : static_cast<int>(a.chars.size()) - 1;
  a.sel = a.synth_index;
  a.time = 0;
  a.playing = true;
  return true;
}

// The database row under the playhead of the selected character (synthesized motion, or a clip of
// the database opened by name), or -1.
int current_row(const App& a) {
  if (!a.db || a.sel < 0 || a.sel >= static_cast<int>(a.chars.size())) return -1;
  const Character& c = a.chars[a.sel];
  const int f = c.frame_at(a.time);
  if (a.sel == a.synth_index && f < static_cast<int>(a.synth_rows.size())) return a.synth_rows[f];
  const auto it = std::find(a.db->info.clips.begin(), a.db->info.clips.end(), c.name);
  if (it == a.db->info.clips.end()) return -1;
  const auto ci = static_cast<std::size_t>(it - a.db->info.clips.begin());
  return f < a.db->info.clip_frames[ci] ? a.db->info.clip_first_row[ci] + f : -1;
}

std::vector<const Transition*> options_at(const App& a, int row) {
  std::vector<const Transition*> out;
  if (!a.db || row < 0) return out;
  for (auto it = std::lower_bound(a.db->transitions.begin(), a.db->transitions.end(), row, [](const Transition&t, int r) { return t.from < r; });
       it != a.db->transitions.end() && it->from == row; ++it)
    if (static_cast<double>(it->probability) >= static_cast<double>(a.threshold)) out.push_back(&*it);
  std::sort(out.begin(), out.end(), [](const Transition* x, const Transition* y) { return x->probability > y->probability; });
  return out;
}

// Takes option k at the playhead: extends the plan and synthesizes it again.
bool choose(App& a, int k) {
  const int row = current_row(a);
  const auto opts = options_at(a, row);
  if (k < 0 || k >= static_cast<int>(opts.size())) {
    fail(a, "no option " + std::to_string(k) + " at this frame (" + std::to_string(opts.size()) + " options)");
    return false;
  }
  const DatabaseRows rows(*a.db);
  const Transition* t = opts[k];
  if (a.sel != a.synth_index) a.plan.clear();  // starting from a database clip: a new plan
  a.plan.push_back({a.db->info.clips[rows.clip_of(row)], rows.frame(row), a.db->info.clips[rows.clip_of(t->to)], rows.frame(t->to)});
  SynthOptions o = synth_options(a);
  o.mode = SynthMode::Plan;
  o.plan = a.plan;
  o.clip = a.plan.front().from_clip;
  o.seconds = kMaxSynthSeconds;  // until the plan's last clip ends
  const double keep = a.time;
  if (!run_synthesis(a, o, "plan of " + std::to_string(a.plan.size()) + " transitions")) {
    a.plan.pop_back();
    return false;
  }
  a.time = keep;
  return true;
}

bool follow_sketch(App& a) {
  if (!a.db) {
    fail(a, "open a motion database first");
    return false;
  }
  if (a.sketch.size() < 2) {
    fail(a, "draw a path on the ground first (at least two points)");
    return false;
  }
  SynthOptions o = synth_options(a);
  o.mode = SynthMode::Path;
  o.seconds = 0;  // as long as the sketched path needs
  for (const Vec3& p : a.sketch) o.path.push_back({p.x, p.z});
  return run_synthesis(a, o, "path of " + std::to_string(a.sketch.size()) + " points");
}

bool follow_spline(App& a) {
  if (!a.db) {
    fail(a, "open a motion database first");
    return false;
  }
  std::vector<GroundPoint> control;
  for (const Vec3& p : a.spline_points) control.push_back({p.x, p.z});
  const auto t0 = std::chrono::steady_clock::now();
  auto curve = sample_spline(a.spline_kind == 1 ? SplineKind::Bezier : SplineKind::CatmullRom, control);
  if (!curve) {
    a.spline_curve.clear();
    fail(a, curve.error().message);
    return false;
  }
  a.spline_curve.clear();
  for (const auto& q : *curve) a.spline_curve.push_back({q[0], 0.004, q[1]});
  SynthOptions o = synth_options(a);
  o.mode = SynthMode::Path;
  o.seconds = 0;
  o.path = std::move(curve).value();
  const double keep = a.time;
  const bool ok =
      run_synthesis(a, o, std::string(a.spline_kind == 1 ? "Bezier" : "Catmull-Rom") + " path of " + std::to_string(control.size()) + " control points");
  a.replan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  a.time = std::min(keep, duration_of(a));
  return ok;
}

const MotionStream* steer_stream(const App& a) { return a.matching ? &a.matching->stream() : a.steering ? &a.steering->stream() : nullptr; }

namespace {
// The stream of whichever controller runs.

// Starts the chosen controller: at clip/frame and placement `at` when given (a live switch keeps
// the character where it is), else at the origin.
bool start_controller(App& a, const std::string& clip, int frame, const Ground* at) {
  const SynthOptions o = synth_options(a);
  a.steering.reset();
  a.matching.reset();
  if (a.steer_match) {
    MatchOptions mo;
    static_cast<StreamOptions&>(mo) = o;
    mo.limits = o.limits;
    mo.clip = clip;
    mo.start_frame = frame;
    if (at) mo.start_at = *at;
    if (!a.match_search) {
      auto s = MatchSearch::build(*a.db, mo.limits, mo);
      if (!s) {
        fail(a, s.error().to_string());
        return false;
      }
      a.match_search = std::move(s).value();
    }
    auto m = Matching::create(*a.db, mo, a.match_search);
    if (!m) {
      fail(a, m.error().to_string());
      return false;
    }
    a.matching.emplace(std::move(m).value());
  } else {
    SteerOptions so;
    static_cast<StreamOptions&>(so) = o;
    so.min_probability = a.threshold;
    so.limits = o.limits;
    so.clip = clip;
    so.start_frame = frame;
    if (at) so.start_at = *at;
    auto s = Steering::create(*a.db, so);
    if (!s) {
      fail(a, s.error().to_string());
      return false;
    }
    a.steering.emplace(std::move(s).value());
  }
  return true;
}
}  // namespace

void switch_steering(App& a, bool match) {
  if (a.steer_match == match && (a.matching || a.steering || !a.db)) return;
  a.steer_match = match;
  const MotionStream* s = steer_stream(a);
  if (!s || !a.db) return;
  const int row = s->row();
  const DatabaseRows rows(*a.db);
  const std::string clip = a.db->info.clips[rows.clip_of(row)];
  const Ground here = s->ground();
  const MotionStream old = *s;  // the new controller goes on from it: no cut
  if (!start_controller(a, clip, rows.frame(row), &here)) return;
  if (a.matching)
    a.matching->continue_from(old);
  else
    a.steering->continue_from(old);
  a.status = std::string("steering by ") + (match ? "motion matching" : "the graph's transitions");
}

void start_steering(App& a) {
  if (!a.db) {
    fail(a, "open a motion database first");
    return;
  }
  a.match_search.reset();  // the tags may have changed
  if (!start_controller(a, "", 0, nullptr)) return;
  Clip one(a.db->skeleton.num_joints(), 1, a.db->clips.front().frame_time());
  steer_stream(a)->copy_to(one, 0);
  Character c = streamed_character(a, "steered", std::move(one));
  c.contacts.clear();
  replace_character(a, a.steer_index, std::move(c), "steer");
  a.steer_index = a.steer_index >= 0 ? a.steer_index : static_cast<int>(a.chars.size()) - 1;
  a.chars[a.steer_index].offset = {};
  a.sel = a.steer_index;
  a.steer_trail.clear();
  a.show_steer = true;
  a.live_seconds = 0;
  a.cam.mode = CameraMode::Track;
}

void stop_steering(App& a) {
  a.steering.reset();
  a.matching.reset();
  a.steer_from_script = false;
}

// One steering frame per 1/fps of time; the character shows the newest frame.
void advance_steering(App& a, double dt) {
  if (!steer_stream(a) || a.steer_index < 0) return;
  Character& c = a.chars[a.steer_index];
  const double ft = c.clip.frame_time();
  a.steer_accum += dt;
  while (a.steer_accum >= ft) {
    a.steer_accum -= ft;
    a.live_seconds += ft;
    if (a.matching)
      a.matching->step(a.steer_input);
    else
      a.steering->step(a.steer_input);
  }
  // The stream is in database units; the character in metres.
  Clip one(a.db->skeleton.num_joints(), 1, ft);
  steer_stream(a)->copy_to(one, 0);
  c.clip = streamed_frame(a, std::move(one), c.source_metres_per_unit);
  c.offset = {};
  const Vec3 root = c.clip.translation(0, 0);
  if (a.steer_trail.empty() || length(a.steer_trail.back() - root) > 0.05) a.steer_trail.push_back({root.x, 0.003, root.z});
  if (a.steer_trail.size() > 3000) a.steer_trail.erase(a.steer_trail.begin());
}

// Keyboard steering: WASD or arrows relative to the camera; shift runs.
void start_crowd(App& a, int n) {
  // An old crowd goes first (its characters are consecutive; those after it move up).
  if (a.crowd_first >= 0) {
    const auto first = a.chars.begin() + a.crowd_first, last = first + static_cast<std::ptrdiff_t>(a.crowd.size());
    a.chars.erase(first, last);
    a.sources.erase(a.sources.begin() + a.crowd_first, a.sources.begin() + a.crowd_first + static_cast<std::ptrdiff_t>(a.crowd.size()));
    const int old = static_cast<int>(a.crowd.size());
    for (int* idx : {&a.steer_index, &a.synth_index})
      if (*idx >= a.crowd_first + old) *idx -= old;
    a.sel = std::min(a.sel, std::max(0, static_cast<int>(a.chars.size()) - 1));
  }
  a.crowd.clear();
  a.crowd_input.clear();
  a.crowd_next.clear();
  a.crowd_first = -1;
  if (n <= 0) return;
  if (!a.db) {
    fail(a, "open a motion database first");
    return;
  }
  if (!a.match_search) {
    auto s = MatchSearch::build(*a.db, synth_options(a).limits, MatchTuning{});
    if (!s) {
      fail(a, s.error().to_string());
      return;
    }
    a.match_search = std::move(s).value();
  }
  const double unit = standard_metres_per_unit(a.db->skeleton);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  a.crowd_first = static_cast<int>(a.chars.size());
  for (int i = 0; i < n; ++i) {
    MatchOptions mo;
    static_cast<StreamOptions&>(mo) = synth_options(a);
    mo.start_at = {2 * kPi * i / n, 2.5 * (i % side - side / 2) / unit, 2.5 * (i / side - side / 2) / unit};
    auto m = Matching::create(*a.db, mo, a.match_search);
    if (!m) {
      fail(a, m.error().to_string());
      return;
    }
    a.crowd.push_back(std::move(m).value());
    a.crowd_input.push_back({mo.start_at.yaw, 1.3});
    a.crowd_next.push_back(1 + (i % 7) * 0.4);
    Clip one(a.db->skeleton.num_joints(), 1, a.db->clips.front().frame_time());
    a.crowd.back().stream().copy_to(one, 0);
    Character c = streamed_character(a, "crowd " + std::to_string(i + 1), std::move(one));
    c.contacts.clear();
    a.chars.push_back(std::move(c));
    a.sources.push_back("crowd");
    a.chars.back().offset = {};
  }
  a.status = std::to_string(n) + " matched characters, each with its own requests";
  a.live_seconds = 0;
  // Framed at once, all of them (a crowd started from a script was a speck on the horizon).
  a.sel = a.crowd_first;
  a.cam = initial_camera(a.chars, CameraMode::Fixed, 0);
}

void advance_crowd(App& a, double dt) {
  if (a.crowd.empty() || a.crowd_first < 0) return;
  const double ft = a.db->clips.front().frame_time();
  a.crowd_accum += dt;
  const auto t0 = std::chrono::steady_clock::now();
  int steps = 0;
  while (a.crowd_accum >= ft) {
    a.crowd_accum -= ft;
    if (!steer_stream(a)) a.live_seconds += ft;  // steering counts it when both run
    ++steps;
    for (std::size_t i = 0; i < a.crowd.size(); ++i) {
      a.crowd_next[i] -= ft;
      if (a.crowd_next[i] <= 0) {  // a new request: a turn of up to 135 degrees, walk or (one in four) run
        a.crowd_rng = a.crowd_rng * 6364136223846793005ULL + 1442695040888963407ULL;
        const int turn = static_cast<int>((a.crowd_rng >> 33) % 7) - 3;
        a.crowd_input[i] = {a.crowd_input[i].yaw + turn * kPi / 4, (a.crowd_rng >> 40) % 4 == 0 ? 3.5 : 1.3};
        a.crowd_next[i] = 2 + static_cast<double>((a.crowd_rng >> 45) % 3);
      }
      a.crowd[i].step(a.crowd_input[i]);
    }
  }
  if (steps > 0) a.crowd_step_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / steps;
  for (std::size_t i = 0; i < a.crowd.size(); ++i) {
    Character& c = a.chars[static_cast<std::size_t>(a.crowd_first) + i];
    Clip one(a.db->skeleton.num_joints(), 1, ft);
    a.crowd[i].stream().copy_to(one, 0);
    c.clip = streamed_frame(a, std::move(one), c.source_metres_per_unit);
    c.offset = {};
  }
}

// Saves the selected character as .bvh, or .glb/.blend with the body drawn (its mesh or the
// mannequin), in metres as drawn.
void save_selected(App& a, const std::string& p) {
  const Character& c = a.chars[a.sel];
  Body body;
  if (c.meshes) body = {*c.meshes, c.bind, c.rest};
  GltfExportOptions go;
  go.metres_per_unit = 1;
  go.body = &body;
  const std::string ext = lower_extension(p);
  const bool glb = ext == ".glb", blend = ext == ".blend";
  Status s = Ok{};
  if (glb) {
    s = save_glb(c.skeleton, c.clip, p, go);
  } else if (blend) {
    const std::string tmp = p + ".tmp" + std::to_string(::getpid()) + ".glb";
    s = save_glb(c.skeleton, c.clip, tmp, go);
    if (s) s = save_blend_from_gltf(tmp, 1.0 / c.clip.frame_time(), p);
    std::error_code ec;
    fs::remove(tmp, ec);
  } else {
    s = save_bvh(bvh_from_motion(c.skeleton, c.clip), p);
  }
  if (!s)
    fail(a, s.error().to_string());
  else
    a.status = "saved " + p;
}

}  // namespace segue::viewer
