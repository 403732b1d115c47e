// segue view: the --script actions and screenshots (app.h).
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

// One action's arguments as read from its line, and how it reports a mistake.
struct Line {
  App& a;
  std::istringstream& in;
  const std::string& text;
  void bad(const std::string& why) const {
    ++a.script_errors;
    fail(a, "script: '" + text + "': " + why);
  }
  std::string rest() const {  // the rest of the line (a path may hold spaces)
    std::string r;
    std::getline(in >> std::ws, r);
    return r;
  }
  std::string word() const {
    std::string w;
    in >> w;
    return w;
  }
};

namespace {

void act_open(const Line& l) {
  if (!open_file(l.a, l.rest())) ++l.a.script_errors;
}
void act_samples(const Line& l) {
  if (!open_samples(l.a)) ++l.a.script_errors;
}
void act_hint(const Line& l) { l.a.show_hint = l.word() != "off"; }
void act_db(const Line& l) {
  if (!open_database(l.a, l.rest())) ++l.a.script_errors;
}
void act_build(const Line& l) {
  App& a = l.a;
  std::snprintf(a.db_out, sizeof a.db_out, "%s", l.rest().c_str());
  start_database_work(a, false);
  if (a.worker.joinable()) a.worker.join();  // scripts wait for it
  a.work_done = true;
  if (!a.work_error.empty()) {
    ++a.script_errors;
    fail(a, a.work_error);
  } else {
    open_database(a, a.work_db);
  }
}
void act_build_option(const Line& l) {
  App& a = l.a;
  std::string name;
  double v = 0;
  if (!(l.in >> name >> v) || !std::isfinite(v) || v < 0) return l.bad("expected a name and a value >= 0");
  ensure_build_weights(a);
  const auto f = static_cast<float>(v);
  if (name == "threshold")
    a.build_threshold = f;
  else if (name == "sigma")
    a.build_sigma = f;
  else if (name == "nu")
    a.build_nu = f;
  else if (name == "height")
    a.build_height = f;
  else if (auto it = std::find(a.weight_names.begin(), a.weight_names.end(), name); it != a.weight_names.end())
    a.weights[it - a.weight_names.begin()] = f;
  else
    return l.bad("no build option or humanoid joint '" + name + "'");
}
void act_play(const Line& l) { l.a.playing = true; }
void act_pause(const Line& l) { l.a.playing = false; }
void act_loop(const Line& l) { l.a.loop = l.word() != "off"; }
void act_speed(const Line& l) { l.in >> l.a.speed; }
void act_seek(const Line& l) { l.in >> l.a.time; }
void act_step(const Line& l) {
  App& a = l.a;
  int n = 1;
  l.in >> n;
  const double ft = a.chars.empty() ? 1.0 / 30 : selected(a).clip.frame_time();
  a.time = std::max(0.0, a.time + n * ft);
}
void act_wait(const Line& l) { l.in >> l.a.wait_frames; }
void act_camera(const Line& l) {
  App& a = l.a;
  const std::string arg = l.word();
  if (arg == "fixed")
    a.cam.mode = CameraMode::Fixed;
  else if (arg == "glue") {
    a.cam.mode = CameraMode::Glue;
    a.cam.glue_set = false;
  } else if (arg == "track")
    a.cam.mode = CameraMode::Track;
  else if (arg == "reset")
    a.cam.reset();
  else if (arg == "frame")
    a.cam = initial_camera(a.chars, a.cam.mode, 0);
  else
    l.bad("camera fixed|glue|track|reset|frame");
}
void act_mode(const Line& l) {
  const std::string arg = l.word();
  if (arg == "lines")
    l.a.scene.mode = RenderMode::Lines;
  else if (arg == "solid")
    l.a.scene.mode = RenderMode::Solid;
  else
    l.bad("mode lines|solid");
}
void act_body(const Line& l) {
  const std::string arg = l.word();
  if (arg == "on")
    l.a.scene.body = true, l.a.scene.skeleton = false;
  else if (arg == "off")
    l.a.scene.body = false;
  else if (arg == "bones")
    l.a.scene.body = true, l.a.scene.skeleton = true;
  else
    l.bad("body on|off|bones");
}
void act_character(const Line& l) {
  const std::string arg = l.rest();
  if (!choose_character(l.a, arg)) l.bad("character FILE|none (a .fbx, .glb, .gltf or .bvh that opens)");
}
void act_panel(const Line& l) {
  App& a = l.a;
  const std::string arg = l.word();
  const bool v = l.word() != "off";
  if (arg == "skeleton")
    a.show_skeleton = v;
  else if (arg == "database")
    a.show_database = v;
  else if (arg == "graphs")
    a.show_graphs = v;
  else if (arg == "convert")
    a.show_convert = v;
  else if (arg == "browser")
    a.show_browser = v;
  else if (arg == "steer")
    a.show_steer = v;
  else if (arg == "build-options")
    a.open_build_options = v ? 1 : 0;  // the database panel's section
  else
    l.bad("no panel '" + arg + "'");
}
void act_select(const Line& l) {
  App& a = l.a;
  const std::string arg = l.word();
  if (a.chars.empty()) return l.bad("nothing open");
  const int j = a.chars[a.sel].skeleton.find(arg);
  if (j < 0) return l.bad("no joint '" + arg + "'");
  a.sel_joint = j;
  a.show_skeleton = true;
}
void act_synth(const Line& l) {
  App& a = l.a;
  const std::string arg = l.word();
  SynthOptions o = synth_options(a);
  if (arg == "random") {
    double s = 0;
    if (l.in >> s) o.seconds = s;
    if (!run_synthesis(a, o, "random walk")) ++a.script_errors;
  } else if (arg == "base") {
    l.in >> o.clip;
    o.mode = SynthMode::Base;
    o.seconds = kMaxSynthSeconds;
    if (!run_synthesis(a, o, "base motion " + o.clip)) ++a.script_errors;
  } else {
    l.bad("synth random [SECONDS] | synth base CLIP");
  }
}
void act_choose(const Line& l) {
  int k = 0;
  l.in >> k;
  if (!choose(l.a, k)) ++l.a.script_errors;
}
void act_highlight(const Line& l) { l.in >> l.a.highlight_option; }
void act_path(const Line& l) {
  App& a = l.a;
  a.sketch.clear();
  double x = 0, z = 0;
  while (l.in >> x >> z) a.sketch.push_back({x, 0.004, z});
  if (!follow_sketch(a)) ++a.script_errors;
}
void act_spline(const Line& l) {
  App& a = l.a;
  const std::string kind = l.word();
  if (kind != "catmull-rom" && kind != "bezier") return l.bad("spline catmull-rom|bezier X1 Z1 X2 Z2 ...");
  a.spline_kind = kind == "bezier" ? 1 : 0;
  a.spline_mode = true;
  a.spline_points.clear();
  double x = 0, z = 0;
  while (l.in >> x >> z) a.spline_points.push_back({x, 0.004, z});
  if (!follow_spline(a)) ++a.script_errors;
}
void act_spline_move(const Line& l) {
  App& a = l.a;
  int k = -1;
  double x = 0, z = 0;
  if (!(l.in >> k >> x >> z) || k < 0 || k >= static_cast<int>(a.spline_points.size())) return l.bad("spline-move K X Z (K a control point of the spline)");
  a.spline_points[k] = {x, 0.004, z};
  if (!follow_spline(a)) ++a.script_errors;
}
void act_tags(const Line& l) {
  std::string rest;
  std::getline(l.in, rest);
  rest.erase(0, rest.find_first_not_of(' '));
  std::snprintf(l.a.tags_text, sizeof l.a.tags_text, "%s", rest == "none" ? "" : rest.c_str());
}
void act_actions(const Line& l) { l.a.group_actions = l.word() != "off"; }
void act_steer(const Line& l) {
  App& a = l.a;
  const std::string arg = l.word();
  if (arg == "off") return stop_steering(a);
  double speed = 1.3;
  l.in >> speed;
  if (!a.steering && !a.matching) start_steering(a);
  if (!a.steering && !a.matching) return l.bad("steering needs a database");
  a.steer_input = {std::stod(arg) * kPi / 180, speed};
  a.steer_from_script = true;
}
void act_steer_mode(const Line& l) {
  const std::string arg = l.word();
  if (arg != "graph" && arg != "match") return l.bad("expected graph or match");
  switch_steering(l.a, arg == "match");
}
void act_crowd(const Line& l) {
  const std::string arg = l.word();
  int n = 0;
  if (arg != "off") {
    try {
      n = std::stoi(arg);
    } catch (const std::exception&) {
      return l.bad("expected a number of characters (1 to 400) or off");
    }
    if (n < 1 || n > 400) return l.bad("expected a number of characters (1 to 400) or off");
  }
  start_crowd(l.a, n);
}
void act_convert(const Line& l) {
  App& a = l.a;
  a.show_convert = true;
  if (a.chars.empty()) return l.bad("nothing open");
  const Character& c = a.chars[a.sel];
  auto def = find_definition("humanoid");
  MapOverrides ov;
  for (const auto& [k, v] : a.overrides) ov[k] = v >= 0 ? std::optional<std::string>(c.skeleton.name(v)) : std::nullopt;
  auto m = def ? map_joints(c.skeleton, &c.clip, *def, ov) : Result<JointMap>(def.error());
  if (!m) return l.bad(m.error().to_string());
  auto r = retarget(c.skeleton, c.clip, def->skeleton(), plan_onto_definition(*def, *m));
  if (!r) return l.bad(r.error().to_string());
  Character out = Character::make(c.name + " (humanoid)", std::move(r->skeleton), std::move(r->clip));
  const Vec3 where = c.offset;  // `c` dies when the list grows
  add_character(a, std::move(out), "convert");
  a.chars.back().offset = where;  // overlaid on the source
}
void act_screenshot(const Line& l) { l.a.pending_screenshot = l.rest(); }
void act_quit(const Line& l) { l.a.quit = true; }

}  // namespace

// The table: what each action takes and does; docs/viewer.md's list is printed from it
// (segue view --list-actions) and a test keeps the two the same.
const ScriptAction kScriptActions[] = {
    {"open", "PATH", "open a motion (.bvh, .amc) or a database (.db, .sqlite)", act_open},
    {"samples", "", "write the built-in sample motions to a temporary folder and open them (the empty start's button)", act_samples},
    {"hint", "on|off", "the first-minute hint (mouse, space, panels); a script starts without it", act_hint},
    {"db", "PATH", "open a motion database", act_db},
    {"build", "DB_PATH", "build a database from the open motion files (waits for it) and open it", act_build},
    {"build-option", "NAME VALUE", "a build option of the database panel: threshold, sigma (0: from the data), nu, height, or a humanoid joint's weight",
     act_build_option},
    {"play", "", "start playback", act_play},
    {"pause", "", "stop playback", act_pause},
    {"loop", "on|off", "loop playback", act_loop},
    {"speed", "X", "playback speed (1: real time)", act_speed},
    {"seek", "SECONDS", "go to a time", act_seek},
    {"step", "N", "move N frames (of the selected motion; negative: back)", act_step},
    {"wait", "FRAMES", "let FRAMES frames be drawn before the next action", act_wait},
    {"camera", "fixed|glue|track|reset|frame", "the camera mode, or reset it, or frame the motions", act_camera},
    {"mode", "lines|solid", "bones as lines, or solid: shaded bodies", act_mode},
    {"body", "on|off|bones", "solid mode: the skinned body (the character's mesh or a mannequin), capsules (off), or the body with the bones drawn over it",
     act_body},
    {"character", "FILE|none", "retarget motions opened and synthesized from now on onto this character (.fbx, .glb, .bvh) and draw its meshes", act_character},
    {"panel", "NAME on|off", "show a panel: skeleton, database, graphs, convert, browser, steer; build-options opens that section", act_panel},
    {"select", "JOINT", "select a joint of the selected motion (its bone highlighted, its curves shown)", act_select},
    {"synth", "random [SECONDS] | base CLIP", "synthesize from the open database", act_synth},
    {"choose", "K", "take the K-th option at the current frame", act_choose},
    {"highlight", "K", "preview the K-th option at the current frame", act_highlight},
    {"path", "X1 Z1 X2 Z2 ...", "follow a sketched path (metres on the ground)", act_path},
    {"spline", "catmull-rom|bezier X1 Z1 X2 Z2 ...", "edit a spline path through (or guided by) these control points (metres) and follow it", act_spline},
    {"spline-move", "K X Z", "move control point K of the spline path (the motion re-plans)", act_spline_move},
    {"tags", "TAG,TAG... | none", "random walks, paths and steering keep to frames with one of these tags", act_tags},
    {"actions", "on|off", "the choice list grouped into actions by pose clusters, or every transition", act_actions},
    {"steer", "YAW_DEG SPEED | off", "steer toward a direction (0: +Z, 90: +X) at a speed in m/s, or stop", act_steer},
    {"steer-mode", "graph|match", "steer by the graph's transitions or by motion matching (switched live, where the character is)", act_steer_mode},
    {"crowd", "N|off", "N characters steered by motion matching, each with its own random requests (one search shared)", act_crowd},
    {"convert", "", "retarget the selected motion onto the humanoid, overlaid", act_convert},
    {"screenshot", "FILE.png", "save the window (and FILE.png.json: joints on screen, panel rectangles)", act_screenshot},
    {"quit", "", "exit (the exit code is 2 when an action failed)", act_quit},
};
const std::span<const ScriptAction> script_actions{kScriptActions};

void run_script_line(App& a, const std::string& line) {
  std::istringstream in(line);
  std::string cmd;
  in >> cmd;
  if (cmd.empty() || cmd[0] == '#') return;
  const Line l{a, in, line};
  for (const ScriptAction& act : script_actions)
    if (cmd == act.name) return act.run(l);
  l.bad("unknown action");
}

std::string script_actions_markdown() {
  const auto cell = [](std::string t) {  // a '|' inside a table cell must be escaped, code spans too
    for (std::size_t at = t.find('|'); at != std::string::npos; at = t.find('|', at + 2)) t.replace(at, 1, "\\|");
    return t;
  };
  std::string out = "| action | arguments | what it does |\n|---|---|---|\n";
  for (const ScriptAction& act : script_actions)
    out += std::string("| `") + act.name + "` | " + (*act.args ? "`" + cell(act.args) + "`" : std::string()) + " | " + cell(act.help) + " |\n";
  return out;
}

void write_screenshot(App& a, int w, int h) {
  const Image im = read_window_pixels(w, h);
  if (auto s = write_png(a.pending_screenshot, im); !s) {
    fail(a, s.error().to_string());
    ++a.script_errors;
  }
  nlohmann::json j;
  j["width"] = w;
  j["height"] = h;
  j["time"] = a.time;
  j["live_seconds"] = a.live_seconds;
  j["error"] = a.error;
  j["status"] = a.status;
  nlohmann::json chars = nlohmann::json::array();
  for (const Character& c : a.chars) {
    nlohmann::json pts = nlohmann::json::array();
    for (const Vec3& p : joint_positions(c, c.frame_at(a.time))) {
      double x = 0, y = 0;
      if (a.cam.project(p, w, h, x, y)) pts.push_back({x, y});
    }
    chars.push_back({{"name", c.name}, {"frame", c.frame_at(a.time)}, {"color", {c.color.r, c.color.g, c.color.b}}, {"joints_px", pts}});
  }
  j["characters"] = chars;
  for (const auto& [name, r] : a.panels) j["panels"][name] = {r.x, r.y, r.w, r.h};
  // The choice at the playhead and the spline path being edited.
  if (a.db) {
    const int at = current_row(a);
    ActionOptions ao;
    ao.min_probability = a.threshold;
    j["choices"] = {{"options", options_at(a, at).size()}, {"actions", at >= 0 ? actions_at(*a.db, at, ao).size() : 0}};
  }
  j["spline"] = {{"points", a.spline_points.size()}, {"curve_points", a.spline_curve.size()}, {"replan_ms", a.replan_ms}};
  // Steering: which method, and for matching what its debugger shows.
  nlohmann::json st = {{"mode", a.matching ? "match" : a.steering ? "graph" : "off"}, {"crowd", a.crowd.size()}, {"crowd_step_ms", a.crowd_step_ms}};
  if (a.steering) st["transitions"] = a.steering->jumps().size();
  if (a.matching) {
    st["switches"] = a.matching->switches().size();
    st["searches"] = a.matching->searches();
    st["desired_points"] = a.matching->desired().size();
    st["predicted_points"] = a.matching->predicted().size();
    nlohmann::json cands = nlohmann::json::array();
    for (const auto& c : a.matching->candidates(5)) cands.push_back({{"row", c.row}, {"cost", c.cost}, {"channels", c.channel_cost}});
    st["candidates"] = cands;
  }
  j["steering"] = st;
  std::ofstream(a.pending_screenshot + ".json") << j.dump(1);
  a.pending_screenshot.clear();
}

}  // namespace segue::viewer
