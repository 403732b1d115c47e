#pragma once
// The viewer's state and the operations its panels, script and main loop share (segue view).
// Files: app.cpp (opening files, database work, synthesis, choices, sketch, steering),
// script.cpp (--script actions, screenshots with their JSON), panels.cpp (the ImGui panels),
// viewer.cpp (the 3D scene, mouse, the main loop; the script actions are listed at its top).
// Internal to apps/viewer; sees no GL or GLFW (viewer.cpp alone does).
#include "viewer.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "segue/base/assert.h"
#include "segue/database/database.h"
#include "segue/synth/matching.h"
#include "segue/synth/steering.h"
#include "segue/synth/synthesizer.h"
#include "segue/view/camera.h"
#include "segue/view/framing.h"
#include "segue/view/image.h"
#include "segue/view/renderer.h"
#include "segue/view/scene.h"
#include "../common/retarget_to.h"

// GLFW's window, opaque here: only viewer.cpp, which opens it, sees GLFW and GL.
struct GLFWwindow;

namespace fs = std::filesystem;

namespace segue::viewer {

struct Rect {
  float x, y, w, h;
};

struct App {
  GLFWwindow* window = nullptr;
  // The character motions are retargeted onto (--character, the "character" action), or none.
  std::optional<cli::CharacterFile> character;
  std::string character_path;
  // Steered and crowd frames onto that character: made on first use for the open database,
  // dropped when the character or the database changes.
  std::optional<cli::FrameRetargeter> stream_retarget;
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
  // The skeleton tree is opened by its checkbox or by selecting a joint (it covered a third of
  // the scene at 1280x720 when it opened by itself).
  bool show_skeleton = false, show_database = false, show_graphs = false, show_convert = false, show_browser = false, show_steer = false;
  std::map<std::string, Rect> panels;  // drawn this frame
  // Database and synthesis.
  std::optional<MotionDatabase> db;
  std::string db_path;
  // The CLI's defaults (SynthOptions): the same database gives the same motion in both.
  float threshold = 0, half_life = static_cast<float>(SynthOptions{}.half_life), seconds = static_cast<float>(SynthOptions{}.seconds);
  int join = 0, in_between = 8, seed = 1, base_clip = 0;
  bool fix_feet = true;         // as synthesis: feet in contact locked by default
  int synth_index = -1;         // the character holding synthesized motion
  std::vector<int> synth_rows;  // its source row per frame
  std::vector<PlanStep> plan;
  int highlight_option = -1;
  bool group_actions = true;  // the choice list as actions (database/actions.h) when the database has clusters
  char tags_text[256] = "";   // --tags for random walks, paths and steering: comma-separated
  // Spline path editing: control points on the ground (metres); the curve they make (wanted) and
  // the root path of the motion that follows it (followed) are drawn.
  bool spline_mode = false;
  int spline_kind = 0;  // 0 centripetal Catmull-Rom, 1 cubic Bezier
  std::vector<Vec3> spline_points, spline_curve;
  int spline_drag = -1;
  double replan_ms = 0;  // the last re-plan's wall time
  // Sketch and steer.
  bool sketch_mode = false, sketch_drawing = false;
  std::vector<Vec3> sketch;  // metres
  std::optional<Steering> steering;
  int steer_index = -1;
  SteerInput steer_input;
  bool steer_from_script = false;
  double steer_accum = 0;
  std::vector<Vec3> steer_trail;
  // Steering by the graph (steering) or by motion matching (matching), switched live; the
  // matched crowd: characters steered independently by random requests, one search shared.
  bool steer_match = false;
  std::optional<Matching> matching;
  std::shared_ptr<const MatchSearch> match_search;
  std::vector<Matching> crowd;
  std::vector<SteerInput> crowd_input;
  std::vector<double> crowd_next;  // seconds until each one's next request
  int crowd_first = -1;            // its first character in chars
  double crowd_accum = 0, crowd_step_ms = 0;
  std::uint64_t crowd_rng = 1;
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
  int open_build_options = -1;  // a script's request to open (1) or close (0) that section; -1 none
  bool crop = true;
  // Convert: manual joint overrides (definition joint -> source joint index, -1 none).
  std::map<std::string, int> overrides;
  // Browser.
  std::string browse_dir = fs::current_path().string();
  char save_path[512] = "out.bvh";
  // Script.
  // The first-minute hint (mouse, space, panels): shown until the first click, wheel or key;
  // a script starts without it ("hint on" shows it).
  bool show_hint = true;
  double live_seconds = 0;  // how long the steered character or the crowd has played (the time line shows it)
  std::vector<std::string> script;
  std::size_t script_pos = 0;
  int wait_frames = 0;
  std::string pending_screenshot;
  bool quit = false;
  int script_errors = 0;
  bool fixed_step = false;
  int frame_count = 0;
};

// The selected character (a.sel clamped to the open ones); there must be at least one.
inline const Character& selected(const App& a) {
  SEGUE_ASSERT(!a.chars.empty(), "selected: no character open");
  return a.chars[std::clamp(a.sel, 0, static_cast<int>(a.chars.size()) - 1)];
}

// app.cpp
void fail(App& a, const std::string& message);
double duration_of(const App& a);
void relayout(App& a);
void add_character(App& a, Character c, const std::string& source);
void replace_character(App& a, int index, Character c, const std::string& source);
bool open_database(App& a, const std::string& path);
void ensure_build_weights(App& a);
void start_database_work(App& a, bool add);
void poll_database_work(App& a);
// Writes the built-in sample motions (segue sample) to a temporary folder and opens them.
bool open_samples(App& a);
// Motions opened from now on are retargeted onto this character (.fbx, .glb, .bvh); "none": not.
bool choose_character(App& a, const std::string& path);
bool open_file(App& a, const std::string& path);
SynthOptions synth_options(const App& a);
void save_selected(App& a, const std::string& path);  // .bvh, .glb or .blend by extension
bool run_synthesis(App& a, const SynthOptions& o, const std::string& label);
int current_row(const App& a);
std::vector<const Transition*> options_at(const App& a, int row);
bool choose(App& a, int k);
bool follow_sketch(App& a);
// Follows the spline of a.spline_points (a.spline_kind), re-planning the whole path.
bool follow_spline(App& a);
void start_steering(App& a);
void stop_steering(App& a);
void advance_steering(App& a, double dt);
const MotionStream* steer_stream(const App& a);  // the steered character's stream, if any
// Graph steering or motion matching from where the steered character is now.
void switch_steering(App& a, bool match);
// N matched characters (0: none) on a grid, each with random requests every few seconds.
void start_crowd(App& a, int n);
void advance_crowd(App& a, double dt);

// script.cpp: the --script actions, a table (name, arguments, help, handler).
struct Line;  // one action's line being read (script.cpp)
struct ScriptAction {
  const char* name;
  const char* args;  // usage of the arguments, "" for none
  const char* help;
  void (*run)(const Line& line);
};
extern const std::span<const ScriptAction> script_actions;
void run_script_line(App& a, const std::string& line);
std::string script_actions_markdown();  // the table as docs/viewer.md lists it
void write_screenshot(App& a, int w, int h);

// panels.cpp
void note_panel(App& a, const char* name);
void hint_panel(App& a);
void main_panel(App& a);
void skeleton_panel(App& a);
void browser_panel(App& a);
void database_panel(App& a);
void graphs_panel(App& a);
void convert_panel(App& a);
void steer_panel(App& a);

// viewer.cpp: what needs the window (GLFW) or GL.
void draw_scene(App& a, int w, int h);
void mouse(App& a, int w, int h);
// WASD or the arrow keys (shift runs) and a gamepad's left stick, relative to the camera.
void keyboard_steering(App& a);
// The window's back buffer, top row first.
Image read_window_pixels(int w, int h);

}  // namespace segue::viewer
