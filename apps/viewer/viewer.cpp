// segue view. One App holds everything the panels show; each frame: script actions, input,
// playback, the 3D scene (Renderer into the default framebuffer), then the ImGui panels over it.
//
// Script actions (one per line, '#' comments), run between frames:
//   open PATH | db PATH | build DB_PATH (from the open files) | build-option threshold|sigma|nu|height VALUE
//   build-option JOINT WEIGHT | play | pause | loop on|off | speed X | seek SECONDS | step N | wait FRAMES
//   camera fixed|glue|track|reset|frame | mode lines|solid | panel NAME on|off (skeleton, database,
//   graphs, convert, browser, steer) | select JOINT | synth random SECONDS | synth base CLIP
//   choose K (take the K-th option at the current frame) | highlight K (preview it)
//   path X1 Z1 X2 Z2 ... (a sketched path, metres) | steer YAW_DEG SPEED | steer off
//   convert (retarget the selected motion onto the humanoid, overlaid) | screenshot FILE.png | quit
// A screenshot also writes FILE.json: the projected joints of every character and the rectangle
// of every panel, so a test can check the picture against what should be in it.
#include "viewer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <atomic>
#include <thread>
#include <sstream>

#include "segue/clip/edit.h"
#include "segue/clip/fk.h"
#include "segue/graph/database.h"
#include "segue/graph/features.h"
#include "segue/synth/ground.h"
#include "segue/graph/plots.h"
#include "segue/io/bvh.h"
#include "segue/io/gltf.h"
#include "segue/io/blender.h"
#include "segue/io/load.h"
#include "segue/io/motion.h"
#include "segue/math/euler.h"
#include "segue/retarget/retarget.h"
#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"
#include "segue/view/image.h"
#include "segue/view/offscreen.h"
#include "segue/view/renderer.h"

namespace fs = std::filesystem;

namespace segue::viewer {
namespace {

struct Rect {
  float x, y, w, h;
};

struct App {
  GLFWwindow* window = nullptr;
  std::unique_ptr<Renderer> renderer;
  std::vector<Character> chars;
  std::vector<std::string> sources;  // file or "synth:..." per character
  double time = 0;
  bool playing = false, loop = true, side_by_side = true;
  float speed = 1;
  Camera cam;
  SceneOptions scene;
  int sel = 0, sel_joint = -1;
  std::string status, error;
  bool show_skeleton = true, show_database = false, show_graphs = false, show_convert = false, show_browser = false, show_steer = false;
  std::map<std::string, Rect> panels;  // drawn this frame
  // Database and synthesis.
  std::optional<MotionDatabase> db;
  std::string db_path;
  float threshold = 0, half_life = 0.1f, seconds = 20;
  int join = 0, in_between = 8, seed = 1, base_clip = 0;
  bool fix_feet = false;
  int synth_index = -1;              // the character holding synthesized motion
  std::vector<int> synth_rows;       // its source row per frame
  std::vector<PlanStep> plan;
  int highlight_option = -1;
  // Sketch and steer.
  bool sketch_mode = false, sketch_drawing = false;
  std::vector<Vec3> sketch;          // metres
  std::optional<Steering> steering;
  int steer_index = -1;
  SteerInput steer_input;
  bool steer_from_script = false;
  double steer_accum = 0;
  std::vector<Vec3> steer_trail;
  // A database build or add running in the background (the window stays live).
  std::thread worker;
  std::atomic<double> work_fraction{0};
  std::atomic<bool> work_done{false};
  std::string work_label, work_error, work_db;
  char db_out[512] = "motion.db";
  // Build options (new databases; "Add them" keeps the database's own): the threshold on P, sigma
  // (0: from the data), Lee's nu, the height weight and one weight per joint of the canonical
  // skeleton (from its definition, until edited).
  float build_threshold = 0.2f, build_sigma = 0, build_nu = 0.003f, build_height = 1.0f;
  std::vector<std::string> weight_names;
  std::vector<float> weights;
  bool crop = true;
  // Convert: manual joint overrides (definition joint -> source joint index, -1 none).
  std::map<std::string, int> overrides;
  // Browser.
  std::string browse_dir = fs::current_path().string();
  char save_path[512] = "out.bvh";
  // Script.
  std::vector<std::string> script;
  std::size_t script_pos = 0;
  int wait_frames = 0;
  std::string pending_screenshot;
  bool quit = false;
  int script_errors = 0;
  bool fixed_step = false;
  int frame_count = 0;
};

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
    if (a.sources[i].rfind("synth:", 0) != 0 && a.sources[i] != "steer" && a.sources[i] != "convert") files.push_back(&a.chars[i]);
  }
  if (!a.side_by_side || files.size() < 2) return;
  std::vector<Character> tmp;
  for (Character* c : files) tmp.push_back(*c);
  arrange_side_by_side(tmp);
  for (std::size_t i = 0; i < files.size(); ++i) files[i]->offset = tmp[i].offset;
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
  c.color = a.chars[static_cast<std::size_t>(index)].color;
  a.chars[static_cast<std::size_t>(index)] = std::move(c);
  a.sources[static_cast<std::size_t>(index)] = source;
  relayout(a);
}

bool open_database(App& a, const std::string& path) {
  auto db = load_database(path);
  if (!db) {
    fail(a, db.error().to_string());
    return false;
  }
  a.db = std::move(db).value();
  a.db_path = path;
  a.show_database = true;
  a.status = "opened database " + path + ": " + std::to_string(a.db->clips.size()) + " clips, " + std::to_string(a.db->transitions.size()) + " transitions";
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
    if (src.rfind("synth:", 0) != 0 && src != "steer" && src != "convert") files.push_back(src);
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
  opts.transitions.min_probability = std::clamp(static_cast<double>(a.build_threshold), 1e-3, 1.0);
  opts.transitions.sigma = std::max(0.0, static_cast<double>(a.build_sigma));
  opts.weights.nu = std::max(0.0, static_cast<double>(a.build_nu));
  opts.weights.height = std::max(0.0, static_cast<double>(a.build_height));
  for (float w : a.weights) opts.weights.joint.push_back(std::max(0.0, static_cast<double>(w)));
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
  if (!a.work_error.empty()) fail(a, a.work_error);
  else open_database(a, a.work_db);
}

bool open_file(App& a, const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".db" || ext == ".sqlite") return open_database(a, path);
  auto m = load_motion(path);
  if (!m) {
    fail(a, m.error().to_string());
    return false;
  }
  add_character(a, Character::make(fs::path(path).stem().string(), std::move(m->motion.skeleton), std::move(m->motion.clip)), path);
  a.status = "opened " + path;
  a.error.clear();
  return true;
}

SynthOptions synth_options(const App& a) {
  SynthOptions o;
  o.seconds = a.seconds;
  o.seed = static_cast<std::uint64_t>(a.seed);
  o.min_probability = a.threshold;
  o.join = a.join == 0 ? JoinMethod::Inertialize : JoinMethod::InBetween;
  o.in_between = a.in_between;
  o.half_life = a.half_life;
  o.lock_feet = a.fix_feet;
  o.crop = a.crop;
  return o;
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
  replace_character(a, a.synth_index, Character::make("synthesized", a.db->skeleton, std::move(r->clip)), "synth:" + label);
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
  const Character& c = a.chars[static_cast<std::size_t>(a.sel)];
  const int f = c.frame_at(a.time);
  if (a.sel == a.synth_index && f < static_cast<int>(a.synth_rows.size())) return a.synth_rows[static_cast<std::size_t>(f)];
  const auto it = std::find(a.db->info.clips.begin(), a.db->info.clips.end(), c.name);
  if (it == a.db->info.clips.end()) return -1;
  const auto ci = static_cast<std::size_t>(it - a.db->info.clips.begin());
  return f < a.db->info.clip_frames[ci] ? a.db->info.clip_first_row[ci] + f : -1;
}

std::vector<const Transition*> options_at(const App& a, int row) {
  std::vector<const Transition*> out;
  if (!a.db || row < 0) return out;
  for (auto it = std::lower_bound(a.db->transitions.begin(), a.db->transitions.end(), row, [](const Transition& t, int r) { return t.from < r; });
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
  const Transition* t = opts[static_cast<std::size_t>(k)];
  if (a.sel != a.synth_index) a.plan.clear();  // starting from a database clip: a new plan
  a.plan.push_back({a.db->info.clips[static_cast<std::size_t>(rows.clip_of(row))], rows.frame(row), a.db->info.clips[static_cast<std::size_t>(rows.clip_of(t->to))], rows.frame(t->to)});
  SynthOptions o = synth_options(a);
  o.mode = SynthMode::Plan;
  o.plan = a.plan;
  o.clip = a.plan.front().from_clip;
  o.seconds = 1e6;  // until the plan's last clip ends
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
  for (const Vec3& p : a.sketch) o.path.push_back({p.x, p.z});
  return run_synthesis(a, o, "path of " + std::to_string(a.sketch.size()) + " points");
}

void start_steering(App& a) {
  if (!a.db) {
    fail(a, "open a motion database first");
    return;
  }
  SteerOptions so;
  static_cast<StreamOptions&>(so) = synth_options(a);
  so.min_probability = a.threshold;
  auto s = Steering::create(*a.db, so);
  if (!s) {
    fail(a, s.error().to_string());
    return;
  }
  a.steering.emplace(std::move(s).value());
  Clip one(a.db->skeleton.num_joints(), 1, a.db->clips.front().frame_time());
  a.steering->stream().copy_to(one, 0);
  Character c = Character::make("steered", a.db->skeleton, std::move(one));
  c.contacts.clear();
  replace_character(a, a.steer_index, std::move(c), "steer");
  a.steer_index = a.steer_index >= 0 ? a.steer_index : static_cast<int>(a.chars.size()) - 1;
  a.chars[static_cast<std::size_t>(a.steer_index)].offset = {};
  a.sel = a.steer_index;
  a.steer_trail.clear();
  a.show_steer = true;
  a.cam.mode = CameraMode::Track;
}

void stop_steering(App& a) {
  a.steering.reset();
  a.steer_from_script = false;
}

// One steering frame per 1/fps of time; the character shows the newest frame.
void advance_steering(App& a, double dt) {
  if (!a.steering || a.steer_index < 0) return;
  Character& c = a.chars[static_cast<std::size_t>(a.steer_index)];
  const double ft = c.clip.frame_time();
  a.steer_accum += dt;
  while (a.steer_accum >= ft) {
    a.steer_accum -= ft;
    a.steering->step(a.steer_input);
  }
  // The stream is in database units; the character in metres.
  Clip one(a.db->skeleton.num_joints(), 1, ft);
  a.steering->stream().copy_to(one, 0);
  clip_scale(one, c.source_metres_per_unit);
  c.clip = std::move(one);
  c.offset = {};
  const Vec3 root = c.clip.translation(0, 0);
  if (a.steer_trail.empty() || length(a.steer_trail.back() - root) > 0.05) a.steer_trail.push_back({root.x, 0.003, root.z});
  if (a.steer_trail.size() > 3000) a.steer_trail.erase(a.steer_trail.begin());
}

// Keyboard steering: WASD or arrows relative to the camera; shift runs.
void keyboard_steering(App& a) {
  if (!a.steering || a.steer_from_script || ImGui::GetIO().WantCaptureKeyboard) return;
  GLFWwindow* w = a.window;
  const auto down = [w](int k1, int k2) { return glfwGetKey(w, k1) == GLFW_PRESS || glfwGetKey(w, k2) == GLFW_PRESS; };
  double fx = 0, fz = 0;
  const Vec3 f = a.cam.target - a.cam.eye();
  const double yaw_cam = std::atan2(f.x, f.z);
  if (down(GLFW_KEY_W, GLFW_KEY_UP)) fz += 1;
  if (down(GLFW_KEY_S, GLFW_KEY_DOWN)) fz -= 1;
  if (down(GLFW_KEY_A, GLFW_KEY_LEFT)) fx += 1;
  if (down(GLFW_KEY_D, GLFW_KEY_RIGHT)) fx -= 1;
  const bool run = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  // Gamepad: left stick, right trigger runs.
  GLFWgamepadstate pad;
  if (glfwJoystickIsGamepad(GLFW_JOYSTICK_1) && glfwGetGamepadState(GLFW_JOYSTICK_1, &pad)) {
    const double sx = pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X], sy = pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y];
    if (sx * sx + sy * sy > 0.04) {
      fx = -sx;
      fz = -sy;
    }
  }
  if (fx == 0 && fz == 0) return;  // keep the last request
  a.steer_input.yaw = yaw_cam + std::atan2(fx, fz);
  a.steer_input.speed = run ? 3.5 : 1.3;
}

void run_script_line(App& a, const std::string& line) {
  std::istringstream in(line);
  std::string cmd;
  in >> cmd;
  if (cmd.empty() || cmd[0] == '#') return;
  std::string arg;
  const auto bad = [&](const std::string& why) {
    ++a.script_errors;
    fail(a, "script: '" + line + "': " + why);
  };
  if (cmd == "open") {
    std::getline(in >> std::ws, arg);
    if (!open_file(a, arg)) ++a.script_errors;
  } else if (cmd == "build") {
    std::getline(in >> std::ws, arg);
    std::snprintf(a.db_out, sizeof a.db_out, "%s", arg.c_str());
    start_database_work(a, false);
    if (a.worker.joinable()) a.worker.join();  // scripts wait for it
    a.work_done = true;
    if (!a.work_error.empty()) {
      ++a.script_errors;
      fail(a, a.work_error);
    } else {
      open_database(a, a.work_db);
    }
  } else if (cmd == "build-option") {
    // build-option threshold|sigma|nu|height VALUE, or build-option JOINT WEIGHT
    std::string name;
    double v = 0;
    if (!(in >> name >> v) || !std::isfinite(v) || v < 0) return bad("expected a name and a value >= 0");
    ensure_build_weights(a);
    const auto f = static_cast<float>(v);
    if (name == "threshold") a.build_threshold = f;
    else if (name == "sigma") a.build_sigma = f;
    else if (name == "nu") a.build_nu = f;
    else if (name == "height") a.build_height = f;
    else if (auto it = std::find(a.weight_names.begin(), a.weight_names.end(), name); it != a.weight_names.end()) a.weights[static_cast<std::size_t>(it - a.weight_names.begin())] = f;
    else return bad("no build option or humanoid joint '" + name + "'");
  } else if (cmd == "db") {
    std::getline(in >> std::ws, arg);
    if (!open_database(a, arg)) ++a.script_errors;
  } else if (cmd == "play") {
    a.playing = true;
  } else if (cmd == "pause") {
    a.playing = false;
  } else if (cmd == "loop") {
    in >> arg;
    a.loop = arg != "off";
  } else if (cmd == "speed") {
    in >> a.speed;
  } else if (cmd == "seek") {
    in >> a.time;
  } else if (cmd == "step") {
    int n = 1;
    in >> n;
    const double ft = a.chars.empty() ? 1.0 / 30 : a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))].clip.frame_time();
    a.time = std::max(0.0, a.time + n * ft);
  } else if (cmd == "wait") {
    in >> a.wait_frames;
  } else if (cmd == "camera") {
    in >> arg;
    if (arg == "fixed") a.cam.mode = CameraMode::Fixed;
    else if (arg == "glue") {
      a.cam.mode = CameraMode::Glue;
      a.cam.glue_set = false;
    } else if (arg == "track") a.cam.mode = CameraMode::Track;
    else if (arg == "reset") a.cam.reset();
    else if (arg == "frame") a.cam = initial_camera(a.chars, a.cam.mode, 0);
    else bad("camera fixed|glue|track|reset|frame");
  } else if (cmd == "mode") {
    in >> arg;
    if (arg == "lines") a.scene.mode = RenderMode::Lines;
    else if (arg == "solid") a.scene.mode = RenderMode::Solid;
    else bad("mode lines|solid");
  } else if (cmd == "panel") {
    std::string on;
    in >> arg >> on;
    const bool v = on != "off";
    if (arg == "skeleton") a.show_skeleton = v;
    else if (arg == "database") a.show_database = v;
    else if (arg == "graphs") a.show_graphs = v;
    else if (arg == "convert") a.show_convert = v;
    else if (arg == "browser") a.show_browser = v;
    else if (arg == "steer") a.show_steer = v;
    else bad("no panel '" + arg + "'");
  } else if (cmd == "select") {
    in >> arg;
    if (a.chars.empty()) return bad("nothing open");
    const int j = a.chars[static_cast<std::size_t>(a.sel)].skeleton.find(arg);
    if (j < 0) return bad("no joint '" + arg + "'");
    a.sel_joint = j;
    a.show_skeleton = true;
  } else if (cmd == "synth") {
    in >> arg;
    SynthOptions o = synth_options(a);
    if (arg == "random") {
      double s = 0;
      if (in >> s) o.seconds = s;
      if (!run_synthesis(a, o, "random walk")) ++a.script_errors;
    } else if (arg == "base") {
      in >> o.clip;
      o.mode = SynthMode::Base;
      o.seconds = 1e6;
      if (!run_synthesis(a, o, "base motion " + o.clip)) ++a.script_errors;
    } else {
      bad("synth random [SECONDS] | synth base CLIP");
    }
  } else if (cmd == "choose") {
    int k = 0;
    in >> k;
    if (!choose(a, k)) ++a.script_errors;
  } else if (cmd == "highlight") {
    in >> a.highlight_option;
  } else if (cmd == "path") {
    a.sketch.clear();
    double x = 0, z = 0;
    while (in >> x >> z) a.sketch.push_back({x, 0.004, z});
    if (!follow_sketch(a)) ++a.script_errors;
  } else if (cmd == "steer") {
    in >> arg;
    if (arg == "off") return stop_steering(a);
    double speed = 1.3;
    in >> speed;
    if (!a.steering) start_steering(a);
    if (!a.steering) return bad("steering needs a database");
    a.steer_input = {std::stod(arg) * kPi / 180, speed};
    a.steer_from_script = true;
  } else if (cmd == "convert") {
    a.show_convert = true;
    if (a.chars.empty()) return bad("nothing open");
    const Character& c = a.chars[static_cast<std::size_t>(a.sel)];
    auto def = find_definition("humanoid");
    MapOverrides ov;
    for (const auto& [k, v] : a.overrides) ov[k] = v >= 0 ? std::optional<std::string>(c.skeleton.name(v)) : std::nullopt;
    auto m = def ? map_joints(c.skeleton, &c.clip, *def, ov) : Result<JointMap>(def.error());
    if (!m) return bad(m.error().to_string());
    auto r = retarget(c.skeleton, c.clip, def->skeleton(), plan_onto_definition(*def, *m));
    if (!r) return bad(r.error().to_string());
    Character out = Character::make(c.name + " (humanoid)", std::move(r->skeleton), std::move(r->clip));
    const Vec3 where = c.offset;  // `c` dies when the list grows
    add_character(a, std::move(out), "convert");
    a.chars.back().offset = where;  // overlaid on the source
  } else if (cmd == "screenshot") {
    std::getline(in >> std::ws, a.pending_screenshot);
  } else if (cmd == "quit") {
    a.quit = true;
  } else {
    bad("unknown action");
  }
}

void write_screenshot(App& a, int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, im.rgba.data());
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  for (int y = 0; y < h / 2; ++y) std::swap_ranges(im.rgba.begin() + static_cast<std::ptrdiff_t>(y * row), im.rgba.begin() + static_cast<std::ptrdiff_t>((y + 1) * row), im.rgba.begin() + static_cast<std::ptrdiff_t>((h - 1 - y) * row));
  if (auto s = write_png(a.pending_screenshot, im); !s) {
    fail(a, s.error().to_string());
    ++a.script_errors;
  }
  nlohmann::json j;
  j["width"] = w;
  j["height"] = h;
  j["time"] = a.time;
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
  std::ofstream(a.pending_screenshot + ".json") << j.dump(1);
  a.pending_screenshot.clear();
}

void note_panel(App& a, const char* name) {
  const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
  a.panels[name] = {p.x, p.y, s.x, s.y};
}

// ---- panels -------------------------------------------------------------------------------------

void main_panel(App& a) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330, 330), ImGuiCond_FirstUseEver);
  ImGui::Begin("segue");
  note_panel(a, "main");
  if (ImGui::Button("Open...")) a.show_browser = true;
  ImGui::SameLine();
  if (ImGui::Checkbox("side by side", &a.side_by_side)) relayout(a);
  for (std::size_t i = 0; i < a.chars.size(); ++i) {
    ImGui::PushID(static_cast<int>(i));
    ImGui::ColorButton("##c", ImVec4(a.chars[i].color.r, a.chars[i].color.g, a.chars[i].color.b, 1), ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
    ImGui::SameLine();
    if (ImGui::Selectable(a.chars[i].name.c_str(), a.sel == static_cast<int>(i))) a.sel = static_cast<int>(i);
    ImGui::PopID();
  }
  ImGui::Separator();
  // Playback.
  if (ImGui::Button(a.playing ? "Pause" : "Play")) a.playing = !a.playing;
  const double ft = a.chars.empty() ? 1.0 / 30 : a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))].clip.frame_time();
  ImGui::SameLine();
  if (ImGui::Button("<")) a.time = std::max(0.0, a.time - ft);
  ImGui::SameLine();
  if (ImGui::Button(">")) a.time += ft;
  ImGui::SameLine();
  ImGui::Checkbox("loop", &a.loop);
  float t = static_cast<float>(a.time);
  if (ImGui::SliderFloat("time", &t, 0, static_cast<float>(std::max(duration_of(a), 1e-3)), "%.2f s")) a.time = t;
  ImGui::SliderFloat("speed", &a.speed, 0.1f, 4.0f, "%.2fx");
  ImGui::Separator();
  // Camera and drawing.
  int mode = static_cast<int>(a.cam.mode);
  ImGui::Text("camera");
  ImGui::SameLine();
  if (ImGui::RadioButton("fixed", &mode, 0)) a.cam.mode = CameraMode::Fixed;
  ImGui::SameLine();
  if (ImGui::RadioButton("glue", &mode, 1)) {
    a.cam.mode = CameraMode::Glue;
    a.cam.glue_set = false;
  }
  ImGui::SameLine();
  if (ImGui::RadioButton("track", &mode, 2)) a.cam.mode = CameraMode::Track;
  if (ImGui::Button("reset")) a.cam.reset();
  ImGui::SameLine();
  if (ImGui::Button("frame")) a.cam = initial_camera(a.chars, a.cam.mode, 0);
  int rm = a.scene.mode == RenderMode::Solid ? 1 : 0;
  ImGui::SameLine();
  if (ImGui::RadioButton("lines", &rm, 0)) a.scene.mode = RenderMode::Lines;
  ImGui::SameLine();
  if (ImGui::RadioButton("solid", &rm, 1)) a.scene.mode = RenderMode::Solid;
  ImGui::Checkbox("trajectory", &a.scene.trajectory);
  ImGui::SameLine();
  ImGui::Checkbox("contacts", &a.scene.contacts);
  ImGui::Separator();
  ImGui::Checkbox("skeleton", &a.show_skeleton);
  ImGui::SameLine();
  ImGui::Checkbox("database", &a.show_database);
  ImGui::SameLine();
  ImGui::Checkbox("graphs", &a.show_graphs);
  ImGui::Checkbox("convert", &a.show_convert);
  ImGui::SameLine();
  ImGui::Checkbox("steer", &a.show_steer);
  if (!a.error.empty()) ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "%s", a.error.c_str());
  else if (!a.status.empty()) ImGui::TextWrapped("%s", a.status.c_str());
  ImGui::End();
}

void skeleton_node(App& a, const Skeleton& s, const std::vector<std::vector<int>>& kids, int j) {
  ImGuiTreeNodeFlags f = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_DefaultOpen | ImGuiTreeNodeFlags_SpanAvailWidth;
  if (kids[static_cast<std::size_t>(j)].empty()) f |= ImGuiTreeNodeFlags_Leaf;
  if (a.sel_joint == j) f |= ImGuiTreeNodeFlags_Selected;
  const bool open = ImGui::TreeNodeEx(reinterpret_cast<void*>(static_cast<std::intptr_t>(j + 1)), f, "%s", s.name(j).c_str());
  if (ImGui::IsItemClicked()) a.sel_joint = j;
  if (open) {
    for (int k : kids[static_cast<std::size_t>(j)]) skeleton_node(a, s, kids, k);
    ImGui::TreePop();
  }
}

void skeleton_panel(App& a) {
  if (!a.show_skeleton || a.chars.empty()) return;
  ImGui::SetNextWindowPos(ImVec2(8, 346), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330, 360), ImGuiCond_FirstUseEver);
  ImGui::Begin("Skeleton", &a.show_skeleton);
  note_panel(a, "skeleton");
  const Character& c = a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))];
  const Skeleton& s = c.skeleton;
  if (a.sel_joint >= 0 && a.sel_joint < s.num_joints() && c.clip.num_frames() > 1) {
    // Rotation curves of the selected joint (local, ZYX Euler degrees, continuous) over the clip;
    // computed once per selection.
    static std::vector<float> curve[3];
    static std::string curve_key;
    const std::string key = c.name + "/" + std::to_string(a.sel) + "/" + std::to_string(a.sel_joint) + "/" + std::to_string(c.clip.num_frames());
    if (key != curve_key) {
      curve_key = key;
      std::array<double, 3> prev{0, 0, 0};
      for (auto& v : curve) v.clear();
      for (int f = 0; f < c.clip.num_frames(); ++f) {
        prev = euler_from_quat(EulerOrder::ZYX, c.clip.rotation(f, a.sel_joint), prev);
        for (int k = 0; k < 3; ++k) curve[k].push_back(static_cast<float>(prev[static_cast<std::size_t>(k)] * 180 / kPi));
      }
    }
    const char* label[3] = {"Z", "Y", "X"};
    ImGui::Text("%s: local rotation (degrees)", s.name(a.sel_joint).c_str());
    for (int k = 0; k < 3; ++k) ImGui::PlotLines(label[k], curve[k].data(), static_cast<int>(curve[k].size()), 0, nullptr, -180, 180, ImVec2(0, 40));
  }
  std::vector<std::vector<int>> kids(static_cast<std::size_t>(s.num_joints()));
  for (int j = 1; j < s.num_joints(); ++j)
    if (s.parent(j) >= 0) kids[static_cast<std::size_t>(s.parent(j))].push_back(j);
  ImGui::BeginChild("tree");
  if (s.num_joints() > 0) skeleton_node(a, s, kids, 0);
  ImGui::EndChild();
  ImGui::End();
}

void browser_panel(App& a) {
  if (!a.show_browser) return;
  ImGui::SetNextWindowSize(ImVec2(420, 380), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowPos(ImVec2(350, 60), ImGuiCond_FirstUseEver);
  ImGui::Begin("Open", &a.show_browser);
  note_panel(a, "browser");
  ImGui::TextWrapped("%s", a.browse_dir.c_str());
  if (ImGui::Button("..")) a.browse_dir = fs::path(a.browse_dir).parent_path().string();
  std::error_code ec;
  std::vector<fs::directory_entry> entries;
  for (const auto& e : fs::directory_iterator(a.browse_dir, fs::directory_options::skip_permission_denied, ec)) entries.push_back(e);
  std::sort(entries.begin(), entries.end(), [](const auto& x, const auto& y) { return x.path().filename() < y.path().filename(); });
  ImGui::BeginChild("files");
  for (const auto& e : entries) {
    const std::string name = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (e.is_directory(ec)) {
      if (ImGui::Selectable((name + "/").c_str())) a.browse_dir = e.path().string();
    } else if (ext == ".bvh" || ext == ".amc" || ext == ".db" || ext == ".sqlite") {
      if (ImGui::Selectable(name.c_str())) open_file(a, e.path().string());
    }
  }
  ImGui::EndChild();
  ImGui::End();
}

void database_panel(App& a) {
  if (!a.show_database) return;
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(ImGui::GetIO().DisplaySize.x - 380), 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(372, 520), ImGuiCond_FirstUseEver);
  ImGui::Begin("Database and synthesis", &a.show_database);
  note_panel(a, "database");
  ImGui::InputText("database file", a.db_out, sizeof a.db_out);
  if (a.worker.joinable()) {
    ImGui::ProgressBar(static_cast<float>(a.work_fraction.load()), ImVec2(-1, 0), a.work_label.c_str());
  } else {
    if (ImGui::Button("Build from the open files")) start_database_work(a, false);
    ImGui::SameLine();
    if (a.db && ImGui::Button("Add them")) start_database_work(a, true);
    if (ImGui::CollapsingHeader("build options")) {
      ensure_build_weights(a);
      ImGui::SliderFloat("build threshold", &a.build_threshold, 0.01f, 1.0f, "P >= %.2f");
      ImGui::InputFloat("sigma (0: data)", &a.build_sigma, 0.01f, 0.1f, "%.3f");
      ImGui::SliderFloat("nu (velocity)", &a.build_nu, 0.0f, 0.05f, "%.4f");
      ImGui::SliderFloat("height weight", &a.build_height, 0.0f, 5.0f, "%.2f");
      ImGui::TextDisabled("joint weights (0: ignored); adding keeps the database's own");
      ImGui::BeginChild("weights", ImVec2(0, 140), true);
      for (std::size_t k = 0; k < a.weights.size(); ++k) ImGui::SliderFloat(a.weight_names[k].c_str(), &a.weights[k], 0.0f, 2.0f, "%.2f");
      ImGui::EndChild();
    }
  }
  if (!a.db) {
    ImGui::TextWrapped("Or open a motion database (segue build DB CLIPS...) with Open... or drop it on the window.");
    ImGui::End();
    return;
  }
  ImGui::Separator();
  ImGui::TextWrapped("%s: %zu clips, %d frames, %zu transitions", fs::path(a.db_path).filename().string().c_str(), a.db->clips.size(), a.db->info.frames, a.db->transitions.size());
  ImGui::SliderFloat("threshold", &a.threshold, 0, 1, "P >= %.2f");
  ImGui::Combo("join", &a.join, "inertialize\0in-between frames\0");
  if (a.join == 0) ImGui::SliderFloat("half-life", &a.half_life, 0.02f, 0.5f, "%.2f s");
  else ImGui::SliderInt("frames", &a.in_between, 0, 30);
  ImGui::Checkbox("fix feet", &a.fix_feet);
  ImGui::SameLine();
  ImGui::Checkbox("crop at dead ends", &a.crop);
  ImGui::SliderFloat("seconds", &a.seconds, 1, 120, "%.0f s");
  ImGui::InputInt("seed", &a.seed);
  if (ImGui::Button("Random walk")) run_synthesis(a, synth_options(a), "random walk");
  std::vector<const char*> names;
  for (const auto& n : a.db->info.clips) names.push_back(n.c_str());
  ImGui::Combo("base", &a.base_clip, names.data(), static_cast<int>(names.size()));
  ImGui::SameLine();
  if (ImGui::Button("Play base")) {
    SynthOptions o = synth_options(a);
    o.mode = SynthMode::Base;
    o.clip = a.db->info.clips[static_cast<std::size_t>(std::clamp(a.base_clip, 0, static_cast<int>(names.size()) - 1))];
    o.seconds = 1e6;
    a.plan.clear();
    run_synthesis(a, o, "base motion " + o.clip);
  }
  ImGui::Separator();
  // Choose transitions: the options at the playhead.
  const int row = current_row(a);
  const auto opts = options_at(a, row);
  if (row < 0) {
    ImGui::TextWrapped("Play a base motion to choose transitions.");
  } else {
    const DatabaseRows rows(*a.db);
    ImGui::Text("%s frame %d: %zu options", a.db->info.clips[static_cast<std::size_t>(rows.clip_of(row))].c_str(), rows.frame(row), opts.size());
    if (!opts.empty()) a.playing = a.playing && !ImGui::IsWindowHovered(ImGuiHoveredFlags_ChildWindows);
    ImGui::BeginChild("options", ImVec2(0, 150), true);
    for (std::size_t k = 0; k < opts.size(); ++k) {
      char label[160];
      std::snprintf(label, sizeof label, "%s frame %d  P %.2f", a.db->info.clips[static_cast<std::size_t>(rows.clip_of(opts[k]->to))].c_str(), rows.frame(opts[k]->to),
                    static_cast<double>(opts[k]->probability));
      if (ImGui::Selectable(label, a.highlight_option == static_cast<int>(k))) a.highlight_option = static_cast<int>(k);
      if (ImGui::IsItemHovered()) a.highlight_option = static_cast<int>(k);
    }
    ImGui::EndChild();
    if (ImGui::Button("Take highlighted") && a.highlight_option >= 0) choose(a, a.highlight_option);
    ImGui::SameLine();
    if (ImGui::Button("Clear plan")) a.plan.clear();
  }
  ImGui::Separator();
  ImGui::Checkbox("sketch a path (drag on the ground)", &a.sketch_mode);
  if (ImGui::Button("Follow path")) follow_sketch(a);
  ImGui::SameLine();
  if (ImGui::Button("Clear path")) a.sketch.clear();
  ImGui::InputText("file", a.save_path, sizeof a.save_path);
  if (ImGui::Button("Save .bvh/.glb/.blend") && a.sel >= 0 && a.sel < static_cast<int>(a.chars.size())) {
    const Character& c = a.chars[static_cast<std::size_t>(a.sel)];
    const std::string p = a.save_path;
    Status s = p.size() > 4 && p.compare(p.size() - 4, 4, ".glb") == 0 ? save_glb(c.skeleton, c.clip, p)
               : p.size() > 6 && p.compare(p.size() - 6, 6, ".blend") == 0 ? save_blend(c.skeleton, c.clip, p)
                                                                             : save_bvh(bvh_from_motion(c.skeleton, c.clip), p);
    if (!s) fail(a, s.error().to_string());
    else a.status = "saved " + p;
  }
  ImGui::End();
}

void graphs_panel(App& a) {
  if (!a.show_graphs) return;
  ImGui::SetNextWindowPos(ImVec2(350, static_cast<float>(ImGui::GetIO().DisplaySize.y - 250)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(540, 240), ImGuiCond_FirstUseEver);
  ImGui::Begin("Graphs", &a.show_graphs);
  note_panel(a, "graphs");
  if (!a.db) {
    ImGui::TextWrapped("Open a motion database for its graphs.");
    ImGui::End();
    return;
  }
  static int kind = 0, clip = 0, other = 0;
  static bool between_only = false;
  std::vector<const char*> names;
  for (const auto& n : a.db->info.clips) names.push_back(n.c_str());
  const int C = static_cast<int>(names.size());
  ImGui::Combo("graph", &kind, "transitions per frame\0jumps between two clips\0clip-by-clip matrix\0");
  clip = std::clamp(clip, 0, C - 1);
  other = std::clamp(other, 0, C - 1);
  const auto play_at = [&](int c, int f) {
    SynthOptions o = synth_options(a);
    o.mode = SynthMode::Base;
    o.clip = names[static_cast<std::size_t>(c)];
    o.seconds = 1e6;
    if (run_synthesis(a, o, "base motion " + o.clip)) {
      a.time = f * a.db->clips[static_cast<std::size_t>(c)].frame_time();
      a.playing = false;
    }
  };
  const auto clicked_fraction = [] { return (ImGui::GetIO().MousePos.x - ImGui::GetItemRectMin().x) / std::max(1.0f, ImGui::GetItemRectSize().x); };
  if (kind == 0) {
    // One clip, or two compared (the second drawn below the first).
    ImGui::Combo("clip", &clip, names.data(), C);
    ImGui::Combo("compare", &other, names.data(), C);
    ImGui::Checkbox("to other clips only", &between_only);
    for (int which : {clip, other}) {
      const auto counts = transitions_per_frame(*a.db, which, a.threshold, between_only);
      std::vector<float> v(counts.begin(), counts.end());
      ImGui::PushID(which);
      ImGui::PlotHistogram("##per_frame", v.data(), static_cast<int>(v.size()), 0, names[static_cast<std::size_t>(which)], 0, FLT_MAX, ImVec2(ImGui::GetContentRegionAvail().x, 50));
      if (ImGui::IsItemClicked() && !v.empty()) play_at(which, std::clamp(static_cast<int>(clicked_fraction() * static_cast<float>(v.size())), 0, static_cast<int>(v.size()) - 1));
      ImGui::PopID();
      if (other == clip) break;
    }
  } else if (kind == 1) {
    // The seed's "main transition jumps": only transitions from one clip into another.
    ImGui::Combo("from", &clip, names.data(), C);
    ImGui::Combo("to", &other, names.data(), C);
    const auto jumps = jumps_between(*a.db, clip, other, a.threshold);
    std::vector<float> v(static_cast<std::size_t>(a.db->info.clip_frames[static_cast<std::size_t>(clip)]), 0.0f);
    for (const auto& j : jumps)
      if (j.from_frame >= 0 && j.from_frame < static_cast<int>(v.size())) v[static_cast<std::size_t>(j.from_frame)] = std::max(v[static_cast<std::size_t>(j.from_frame)], static_cast<float>(j.probability));
    ImGui::PlotHistogram("##jumps", v.data(), static_cast<int>(v.size()), 0, "best jump probability per frame (click: play there)", 0, 1, ImVec2(ImGui::GetContentRegionAvail().x, 90));
    if (ImGui::IsItemClicked() && !v.empty()) play_at(clip, std::clamp(static_cast<int>(clicked_fraction() * static_cast<float>(v.size())), 0, static_cast<int>(v.size()) - 1));
    ImGui::Text("%zu transitions", jumps.size());
  } else {
    // Transitions from row clip to column clip, shaded by count (log scale); hover for numbers.
    static std::vector<int> matrix;
    static std::size_t matrix_for = 0;
    if (matrix_for != a.db->transitions.size() + static_cast<std::size_t>(C)) {
      matrix.assign(static_cast<std::size_t>(C * C), 0);
      for (const Transition& t : a.db->transitions) ++matrix[static_cast<std::size_t>(a.db->clip_of(t.from) * C + a.db->clip_of(t.to))];
      matrix_for = a.db->transitions.size() + static_cast<std::size_t>(C);
    }
    const int most = std::max(1, *std::max_element(matrix.begin(), matrix.end()));
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const float cell = std::clamp(150.0f / static_cast<float>(C), 2.0f, 24.0f);
    ImDrawList* dl = ImGui::GetWindowDrawList();
    for (int r = 0; r < C; ++r)
      for (int c = 0; c < C; ++c) {
        const int n = matrix[static_cast<std::size_t>(r * C + c)];
        const float t = n ? static_cast<float>(std::log1p(n) / std::log1p(most)) : 0.0f;
        const ImVec2 p0(origin.x + static_cast<float>(c) * cell, origin.y + static_cast<float>(r) * cell);
        dl->AddRectFilled(p0, ImVec2(p0.x + cell, p0.y + cell), ImGui::GetColorU32(ImVec4(0.1f + 0.9f * t, 0.2f + 0.5f * t, 0.5f - 0.4f * t, 1)));
      }
    ImGui::InvisibleButton("matrix", ImVec2(cell * static_cast<float>(C), cell * static_cast<float>(C)));
    if (ImGui::IsItemHovered()) {
      const ImVec2 m = ImGui::GetIO().MousePos;
      const int c = std::clamp(static_cast<int>((m.x - origin.x) / cell), 0, C - 1), r = std::clamp(static_cast<int>((m.y - origin.y) / cell), 0, C - 1);
      ImGui::SetTooltip("%s -> %s: %d transitions", names[static_cast<std::size_t>(r)], names[static_cast<std::size_t>(c)], matrix[static_cast<std::size_t>(r * C + c)]);
      if (ImGui::IsItemClicked()) {
        clip = r;
        other = c;
        kind = 1;
      }
    }
  }
  ImGui::End();
}

void convert_panel(App& a) {
  if (!a.show_convert || a.chars.empty()) return;
  ImGui::SetNextWindowPos(ImVec2(350, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(380, 420), ImGuiCond_FirstUseEver);
  ImGui::Begin("Convert", &a.show_convert);
  note_panel(a, "convert");
  const Character& c = a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))];
  static std::string cached_for;
  static std::optional<JointMap> map;
  static std::optional<SkeletonDefinition> def;
  std::string key = c.name + std::to_string(c.skeleton.num_joints());
  for (const auto& [k, v] : a.overrides) key += "|" + k + "=" + std::to_string(v);
  if (cached_for != key) {
    cached_for = key;
    map.reset();
    if (auto d = find_definition("humanoid")) {
      def = std::move(d).value();
      MapOverrides ov;
      for (const auto& [k, v] : a.overrides) ov[k] = v >= 0 ? std::optional<std::string>(c.skeleton.name(v)) : std::nullopt;
      if (auto m = map_joints(c.skeleton, &c.clip, *def, ov)) map = std::move(m).value();
      else fail(a, m.error().to_string());
    }
  }
  if (!map || !def) {
    ImGui::Text("no mapping onto the humanoid");
    ImGui::End();
    return;
  }
  ImGui::Text("%s onto humanoid: %d of %d joints mapped", c.name.c_str(), map->num_mapped(), def->skeleton().num_joints());
  if (ImGui::Button("Retarget and overlay")) run_script_line(a, "convert");
  ImGui::SameLine();
  if (ImGui::Button("Reset overrides")) a.overrides.clear();
  ImGui::TextWrapped("Click a source joint to override it; the retargeted motion is saved from the main list (select it, then Save in the database panel or below).");
  static char out[512] = "converted.bvh";
  ImGui::InputText("##out", out, sizeof out);
  ImGui::SameLine();
  if (ImGui::Button("Save selected")) {
    const Character& s = a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))];
    if (auto st = save_bvh(bvh_from_motion(s.skeleton, s.clip), out); !st) fail(a, st.error().to_string());
    else a.status = std::string("saved ") + out;
  }
  ImGui::BeginChild("map");
  ImGui::Columns(3);
  for (int j = 0; j < def->skeleton().num_joints(); ++j) {
    const JointMatch& m = map->joints[static_cast<std::size_t>(j)];
    ImGui::TextUnformatted(def->skeleton().name(j).c_str());
    ImGui::NextColumn();
    ImGui::PushID(j);
    if (ImGui::BeginCombo("##src", m.source >= 0 ? c.skeleton.name(m.source).c_str() : "-")) {
      if (ImGui::Selectable("- (none)")) a.overrides[def->skeleton().name(j)] = -1;
      for (int k = 0; k < c.skeleton.num_joints(); ++k)
        if (ImGui::Selectable(c.skeleton.name(k).c_str(), k == m.source)) a.overrides[def->skeleton().name(j)] = k;
      ImGui::EndCombo();
    }
    ImGui::PopID();
    ImGui::NextColumn();
    ImGui::Text("%s %.2f", std::string(map_method_name(m.method)).c_str(), m.confidence);
    ImGui::NextColumn();
  }
  ImGui::Columns(1);
  ImGui::EndChild();
  ImGui::End();
}

void steer_panel(App& a) {
  if (!a.show_steer) return;
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(ImGui::GetIO().DisplaySize.x - 300), static_cast<float>(ImGui::GetIO().DisplaySize.y - 150)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(292, 140), ImGuiCond_FirstUseEver);
  ImGui::Begin("Steer", &a.show_steer);
  note_panel(a, "steer");
  if (!a.steering) {
    if (ImGui::Button("Start steering")) start_steering(a);
    ImGui::TextWrapped("WASD or arrows (relative to the camera), shift to run; a gamepad's left stick.");
  } else {
    ImGui::Text("heading %.0f deg, %.1f m/s", a.steer_input.yaw * 180 / kPi, a.steer_input.speed);
    ImGui::Text("%zu transitions", a.steering->jumps().size());
    if (ImGui::Button("Stop")) stop_steering(a);
  }
  ImGui::End();
}

// ---- the scene ------------------------------------------------------------------------------------

void draw_scene(App& a, int w, int h) {
  std::vector<int> frames;
  for (const Character& c : a.chars) frames.push_back(c.frame_at(a.time));
  SceneOptions so = a.scene;
  so.highlight_character = a.sel;
  so.highlight_joint = a.sel_joint;
  std::vector<Character> extra;
  // A preview of the highlighted option: the target pose where the jump would put it.
  const int row = current_row(a);
  const auto opts = options_at(a, row);
  if (a.db && a.highlight_option >= 0 && a.highlight_option < static_cast<int>(opts.size()) && a.sel >= 0 && a.sel < static_cast<int>(a.chars.size())) {
    const DatabaseRows rows(*a.db);
    const int to = opts[static_cast<std::size_t>(a.highlight_option)]->to;
    const Character& cur = a.chars[static_cast<std::size_t>(a.sel)];
    // The target pose placed as the jump would place it: its root turned to the current heading
    // and moved onto the current root (on the floor), in the database's units, then shown in metres.
    const Clip& tc = a.db->clips[static_cast<std::size_t>(rows.clip_of(to))];
    const int tf = rows.frame(to);
    const int cf = cur.frame_at(a.time);
    const double to_units = 1 / cur.source_metres_per_unit;
    const Vec3 here = (cur.clip.translation(cf, 0) + cur.offset) * to_units;
    const Ground g_to = rows.ground(to);
    const double turn = heading_of(cur.clip.rotation(cf, 0)) - g_to.yaw;
    Clip pose(a.db->skeleton.num_joints(), 1, tc.frame_time());
    for (int j = 0; j < pose.num_joints(); ++j) {
      pose.rotation(0, j) = tc.rotation(tf, j);
      pose.translation(0, j) = tc.translation(tf, j);
    }
    pose.rotation(0, 0) = quat_normalize(quat_from_axis_index(1, turn) * pose.rotation(0, 0));
    const Vec3 p = apply(Ground{turn, 0, 0}, tc.translation(tf, 0) - Vec3{g_to.x, 0, g_to.z});
    pose.translation(0, 0) = Vec3{here.x + p.x, p.y, here.z + p.z};
    Character ghost = Character::make("preview", a.db->skeleton, std::move(pose), Color{0.95f, 0.95f, 0.95f, 1});
    ghost.contacts.clear();
    extra.push_back(std::move(ghost));
  }
  DrawList d;
  if (extra.empty()) {
    d = build_draw_list(a.chars, frames, so);
  } else {
    std::vector<Character> all = a.chars;
    all.insert(all.end(), extra.begin(), extra.end());
    frames.push_back(0);
    d = build_draw_list(all, frames, so);
  }
  a.renderer->draw(d, a.cam, 0, 0, w, h);
  std::vector<DrawList::Line> lines;
  for (std::size_t k = 1; k < a.sketch.size(); ++k) lines.push_back({a.sketch[k - 1], a.sketch[k], Color{0.1f, 0.2f, 0.9f, 1}});
  for (std::size_t k = 1; k < a.steer_trail.size(); ++k) lines.push_back({a.steer_trail[k - 1], a.steer_trail[k], Color{0.2f, 0.6f, 0.2f, 1}});
  if (!lines.empty()) a.renderer->draw_lines(lines, a.cam, w, h);
}

void mouse(App& a, int w, int h) {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  const ImVec2 d = io.MouseDelta;
  if (a.sketch_mode) {
    Vec3 g;
    if (ImGui::IsMouseClicked(0)) {
      a.sketch.clear();
      a.sketch_drawing = true;
    }
    if (a.sketch_drawing && ImGui::IsMouseDown(0) && a.cam.ground_point(io.MousePos.x, io.MousePos.y, w, h, g))
      if (a.sketch.empty() || length(a.sketch.back() - g) > 0.15) a.sketch.push_back({g.x, 0.004, g.z});
    if (a.sketch_drawing && ImGui::IsMouseReleased(0)) {
      a.sketch_drawing = false;
      follow_sketch(a);
    }
  } else if (ImGui::IsMouseDown(0)) {
    a.cam.orbit(d.x, d.y);
  }
  if (ImGui::IsMouseDown(1) || ImGui::IsMouseDown(2)) a.cam.pan(d.x, d.y, h);
  if (io.MouseWheel != 0) a.cam.zoom(io.MouseWheel);
}

void on_drop(GLFWwindow* w, int count, const char** paths) {
  App& a = *static_cast<App*>(glfwGetWindowUserPointer(w));
  for (int i = 0; i < count; ++i) open_file(a, paths[i]);
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// Mesa's GLX/DRI driver, loaded with dlopen, keeps allocations it never frees, some made lazily at
// the first frames (reported against an unloaded "<unknown module>", so no suppression can name
// them). Leak checking is off while the viewer runs; the library it calls is leak-checked by the
// other tests.
struct LeakCheckOff {
  LeakCheckOff() { __lsan_disable(); }
  ~LeakCheckOff() { __lsan_enable(); }
};
#else
struct LeakCheckOff {
  LeakCheckOff() {}  // user-provided: a guard variable, not an unused one
};
#endif

int run_viewer(const ViewerArgs& args) {
  const LeakCheckOff no_leak_check;
  if (!glfwInit()) {
    std::fprintf(stderr, "segue view: cannot start GLFW (no display? run under xvfb-run, or use segue render)\n");
    return 2;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_STENCIL_BITS, 8);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  App a;
  a.fixed_step = args.fixed_step || !args.script.empty();
  a.window = glfwCreateWindow(args.width, args.height, "segue", nullptr, nullptr);
  if (!a.window) {
    std::fprintf(stderr, "segue view: cannot open a window with an OpenGL 3.3 core context\n");
    glfwTerminate();
    return 2;
  }
  glfwMakeContextCurrent(a.window);
  glfwSwapInterval(a.fixed_step ? 0 : 1);
  glfwSetWindowUserPointer(a.window, &a);
  glfwSetDropCallback(a.window, on_drop);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the layout is the program's, not a file's
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(a.window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  auto r = Renderer::create();
  if (!r) {
    std::fprintf(stderr, "segue view: %s\n", r.error().to_string().c_str());
    return 2;
  }
  a.renderer = std::move(r).value();
  for (const auto& f : args.files) open_file(a, f);
  if (!args.script.empty()) {
    std::ifstream in(args.script);
    if (!in) {
      std::fprintf(stderr, "segue view: %s: cannot read the script\n", args.script.c_str());
      return 2;
    }
    for (std::string line; std::getline(in, line);) a.script.push_back(line);
  }
  auto last = std::chrono::steady_clock::now();
  std::vector<double> frame_ms;
  while (!glfwWindowShouldClose(a.window) && !a.quit) {
    const auto frame_start = std::chrono::steady_clock::now();
    glfwPollEvents();
    // Script: actions until a wait or a screenshot.
    while (a.wait_frames == 0 && a.pending_screenshot.empty() && a.script_pos < a.script.size() && !a.quit) run_script_line(a, a.script[a.script_pos++]);
    if (a.wait_frames > 0) --a.wait_frames;
    if (!a.script.empty() && a.script_pos >= a.script.size() && a.wait_frames == 0 && a.pending_screenshot.empty()) a.quit = true;
    const auto now = std::chrono::steady_clock::now();
    const double dt = a.fixed_step ? 1.0 / 60 : std::min(0.1, std::chrono::duration<double>(now - last).count());
    last = now;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int w = 0, h = 0;
    glfwGetFramebufferSize(a.window, &w, &h);
    mouse(a, w, h);
    keyboard_steering(a);
    if (!ImGui::GetIO().WantCaptureKeyboard && ImGui::IsKeyPressed(GLFW_KEY_SPACE)) a.playing = !a.playing;
    if (a.playing) {
      a.time += dt * static_cast<double>(a.speed);
      const double d = duration_of(a);
      if (a.time > d) a.time = a.loop && d > 0 ? std::fmod(a.time, d) : d;
    }
    advance_steering(a, a.steering ? dt : 0);
    poll_database_work(a);
    if (!a.chars.empty()) {
      const Character& c = a.chars[static_cast<std::size_t>(std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1))];
      a.cam.follow(joint_positions(c, c.frame_at(a.time)).front());
    }
    a.panels.clear();
    main_panel(a);
    skeleton_panel(a);
    browser_panel(a);
    database_panel(a);
    graphs_panel(a);
    convert_panel(a);
    steer_panel(a);
    ImGui::Render();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (a.chars.empty()) {
      glViewport(0, 0, w, h);
      glClearColor(0.80f, 0.84f, 0.88f, 1);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    } else {
      draw_scene(a, w, h);
    }
    glViewport(0, 0, w, h);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!a.pending_screenshot.empty()) write_screenshot(a, w, h);
    glfwSwapBuffers(a.window);
    if (args.stats) {
      glFinish();
      frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frame_start).count());
    }
    ++a.frame_count;
  }
  if (args.stats && frame_ms.size() > 20) {
    std::vector<double> v(frame_ms.begin() + 10, frame_ms.end());  // after warm-up
    double sum = 0;
    for (double x : v) sum += x;
    std::sort(v.begin(), v.end());
    std::printf("segue view: %zu frames at %dx%d with %zu characters: %.2f ms mean (%.0f frames/s), %.2f ms 95th percentile\n", v.size(), args.width, args.height, a.chars.size(),
                sum / static_cast<double>(v.size()), 1000.0 * static_cast<double>(v.size()) / sum, v[v.size() * 95 / 100]);
  }
  if (a.worker.joinable()) a.worker.join();  // a build in flight finishes (its file is written atomically)
  a.renderer.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(a.window);
  glfwTerminate();
  return a.script_errors > 0 ? 2 : 0;
}

}  // namespace segue::viewer
