// segue view. One App holds everything the panels show; each frame: script actions, input,
// playback, the 3D scene (Renderer into the default framebuffer), then the ImGui panels over it.
//
// Script actions (one per line, '#' comments), run between frames: the table in script.cpp
// (kScriptActions), listed in docs/viewer.md and by `segue view --list-actions`.
// A screenshot also writes FILE.json: the projected joints of every character and the rectangle
// of every panel, so a test can check the picture against what should be in it.
#include "app.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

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

void keyboard_steering(App& a) {
  if (!steer_stream(a) || a.steer_from_script || ImGui::GetIO().WantCaptureKeyboard) return;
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

Image read_window_pixels(int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, im.rgba.data());
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  for (int y = 0; y < h / 2; ++y)
    std::swap_ranges(im.rgba.begin() + static_cast<std::ptrdiff_t>(y * row), im.rgba.begin() + static_cast<std::ptrdiff_t>((y + 1) * row),
                     im.rgba.begin() + static_cast<std::ptrdiff_t>((h - 1 - y) * row));
  return im;
}

// Long: one frame of the 3D view (layout, camera, draw list, the sketch, spline, trail and
// choice preview over it), in drawing order; each part is a few lines of the same draw list.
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
    const int to = opts[a.highlight_option]->to;
    const Character& cur = a.chars[a.sel];
    // The target pose placed as the jump would place it: its root turned to the current heading
    // and moved onto the current root (on the floor), in the database's units, then shown in metres.
    const Clip& tc = a.db->clips[rows.clip_of(to)];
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
  // Bodies with many vertices cast capsule shadows: the meshes' own would cost a second pass over
  // every triangle, under software GL a large share of a frame (docs/design_figures.md).
  RenderStyle style;
  std::size_t body_vertices = 0;
  for (const auto& sk : d.skins)
    for (const auto& mesh : *sk.meshes) body_vertices += mesh.positions.size();
  style.mesh_shadows = body_vertices <= 20000;
  a.renderer->draw(d, a.cam, 0, 0, w, h, style);
  std::vector<DrawList::Line> lines;
  for (std::size_t k = 1; k < a.sketch.size(); ++k) lines.push_back({a.sketch[k - 1], a.sketch[k], Color{0.1f, 0.2f, 0.9f, 1}});
  for (std::size_t k = 1; k < a.steer_trail.size(); ++k) lines.push_back({a.steer_trail[k - 1], a.steer_trail[k], Color{0.2f, 0.6f, 0.2f, 1}});
  // Motion matching: the wanted trajectory (cyan) and where the playing frame's own goes (magenta),
  // from the root, with a tick for the facing at each point.
  if (a.matching && a.steer_index >= 0) {
    const double u = a.chars[a.steer_index].source_metres_per_unit;
    const Ground here = a.matching->stream().ground();
    const auto polyline = [&](const std::vector<Ground>& pts, Color c) {
      Vec3 prev{here.x * u, 0.01, here.z * u};
      for (const Ground& g : pts) {
        const Vec3 p{g.x * u, 0.01, g.z * u};
        lines.push_back({prev, p, c});
        lines.push_back({p, p + Vec3{std::sin(g.yaw) * 0.2, 0, std::cos(g.yaw) * 0.2}, c});
        prev = p;
      }
    };
    polyline(a.matching->desired(), Color{0.1f, 0.85f, 0.9f, 1});
    polyline(a.matching->predicted(), Color{0.9f, 0.2f, 0.8f, 1});
  }
  // A spline path: its control points (crosses), the wanted curve (blue) and the followed root path (orange).
  for (const Vec3& p : a.spline_points) {
    const double r = a.spline_drag >= 0 && &p == &a.spline_points[a.spline_drag] ? 0.25 : 0.15;
    lines.push_back({p + Vec3{-r, 0, 0}, p + Vec3{r, 0, 0}, Color{0.9f, 0.1f, 0.1f, 1}});
    lines.push_back({p + Vec3{0, 0, -r}, p + Vec3{0, 0, r}, Color{0.9f, 0.1f, 0.1f, 1}});
  }
  if (a.spline_kind == 1)
    for (std::size_t k = 1; k < a.spline_points.size(); ++k)
      if (k % 3 != 2) lines.push_back({a.spline_points[k - 1], a.spline_points[k], Color{0.6f, 0.6f, 0.6f, 1}});  // Bezier handles
  for (std::size_t k = 1; k < a.spline_curve.size(); ++k) lines.push_back({a.spline_curve[k - 1], a.spline_curve[k], Color{0.1f, 0.3f, 0.95f, 1}});
  if (!a.spline_curve.empty() && a.synth_index >= 0 && a.synth_index < static_cast<int>(a.chars.size())) {
    const Clip& c = a.chars[a.synth_index].clip;
    const double u = a.chars[a.synth_index].metres_per_unit;
    for (int f = 1; f < c.num_frames(); ++f) {
      const Vec3 p0 = c.translation(f - 1, 0), p1 = c.translation(f, 0);
      lines.push_back({Vec3{p0.x * u, 0.006, p0.z * u}, Vec3{p1.x * u, 0.006, p1.z * u}, Color{0.95f, 0.55f, 0.1f, 1}});
    }
  }
  if (!lines.empty()) a.renderer->draw_lines(lines, a.cam, w, h);
}

void mouse(App& a, int w, int h) {
  ImGuiIO& io = ImGui::GetIO();
  if (ImGui::IsAnyMouseDown() || io.MouseWheel != 0 || !io.InputQueueCharacters.empty() || ImGui::IsKeyPressed(GLFW_KEY_SPACE)) a.show_hint = false;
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
  } else if (a.spline_mode) {
    Vec3 g;
    const bool on_ground = a.cam.ground_point(io.MousePos.x, io.MousePos.y, w, h, g);
    g.y = 0.004;
    const auto nearest = [&](double within) {
      int best = -1;
      double bd = within;
      for (std::size_t k = 0; k < a.spline_points.size(); ++k)
        if (const double e = length(a.spline_points[k] - g); e < bd) bd = e, best = static_cast<int>(k);
      return best;
    };
    if (on_ground && ImGui::IsMouseClicked(0)) {
      a.spline_drag = nearest(0.4);
      if (a.spline_drag < 0) {
        if (io.KeyShift && a.spline_points.size() >= 2) {
          // Insert on the nearest segment.
          std::size_t at = 1;
          double bd = 1e300;
          for (std::size_t k = 1; k < a.spline_points.size(); ++k) {
            const Vec3 p = a.spline_points[k - 1], q = a.spline_points[k], e = q - p;
            const double t = std::clamp(dot(g - p, e) / std::max(1e-12, dot(e, e)), 0.0, 1.0);
            if (const double dd = length(p + e * t - g); dd < bd) bd = dd, at = k;
          }
          a.spline_points.insert(a.spline_points.begin() + static_cast<std::ptrdiff_t>(at), g);
        } else {
          a.spline_points.push_back(g);
        }
        if (a.spline_points.size() >= 2) follow_spline(a);
      }
    }
    if (a.spline_drag >= 0 && ImGui::IsMouseDown(0) && on_ground && (d.x != 0 || d.y != 0)) {
      a.spline_points[a.spline_drag] = g;
      if (a.spline_points.size() >= 2) follow_spline(a);  // live: the motion re-plans as the point moves
    }
    if (ImGui::IsMouseReleased(0)) a.spline_drag = -1;
    if (on_ground && ImGui::IsMouseClicked(1))
      if (const int k = nearest(0.4); k >= 0) {
        a.spline_points.erase(a.spline_points.begin() + k);
        if (a.spline_points.size() >= 2)
          follow_spline(a);
        else
          a.spline_curve.clear();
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

namespace {
// GLFW's window with a GL 3.3 core context, ImGui on it, the renderer. False (with a message)
// when any of them cannot be had.
bool open_window(App& a, const ViewerArgs& args) {
  if (!glfwInit()) {
    std::fprintf(stderr, "segue view: cannot start GLFW (no display? run under xvfb-run, or use segue render)\n");
    return false;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_STENCIL_BITS, 8);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  a.window = glfwCreateWindow(args.width, args.height, "segue", nullptr, nullptr);
  if (!a.window) {
    std::fprintf(stderr, "segue view: cannot open a window with an OpenGL 3.3 core context\n");
    glfwTerminate();
    return false;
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
    return false;
  }
  a.renderer = std::move(r).value();
  return true;
}

// One frame: script actions, input, playback and steering, the panels, the scene, the screenshot.
void run_frame(App& a, double dt) {
  // Script: actions until a wait or a screenshot.
  while (a.wait_frames == 0 && a.pending_screenshot.empty() && a.script_pos < a.script.size() && !a.quit) run_script_line(a, a.script[a.script_pos++]);
  if (a.wait_frames > 0) --a.wait_frames;
  if (!a.script.empty() && a.script_pos >= a.script.size() && a.wait_frames == 0 && a.pending_screenshot.empty()) a.quit = true;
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
  advance_steering(a, a.steering || a.matching ? dt : 0);
  advance_crowd(a, dt);
  poll_database_work(a);
  if (!a.chars.empty()) {  // every character stays in the picture (framing.h)
    std::vector<int> frames;
    for (const Character& c : a.chars) frames.push_back(c.frame_at(a.time));
    follow_group(a.cam, a.chars, frames);
  }
  a.panels.clear();
  hint_panel(a);
  main_panel(a);
  skeleton_panel(a);
  browser_panel(a);
  database_panel(a);
  graphs_panel(a);
  convert_panel(a);
  steer_panel(a);
  ImGui::Render();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  draw_scene(a, w, h);  // with nothing open too: the ground and the sky
  glViewport(0, 0, w, h);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (!a.pending_screenshot.empty()) write_screenshot(a, w, h);
  glfwSwapBuffers(a.window);
}

void print_frame_stats(const App& a, const ViewerArgs& args, const std::vector<double>& frame_ms) {
  if (frame_ms.size() <= 20) return;
  std::vector<double> v(frame_ms.begin() + 10, frame_ms.end());  // after warm-up
  double sum = 0;
  for (double x : v) sum += x;
  std::sort(v.begin(), v.end());
  std::printf("segue view: %zu frames at %dx%d with %zu characters: %.2f ms mean (%.0f frames/s), %.2f ms 95th percentile\n", v.size(), args.width, args.height,
              a.chars.size(), sum / static_cast<double>(v.size()), 1000.0 * static_cast<double>(v.size()) / sum, v[v.size() * 95 / 100]);
}
}  // namespace

int run_viewer(const ViewerArgs& args) {
  App a;
  a.fixed_step = args.fixed_step || !args.script.empty();
  if (!open_window(a, args)) return 2;
  if (!args.character.empty() && !choose_character(a, args.character)) return 2;
  for (const auto& f : args.files) open_file(a, f);
  if (a.chars.empty()) {  // the empty start looks at the ground from a person's distance (the grid's units: centimetres)
    a.cam.target = {0, 80, 0};
    a.cam.distance = 600;
  }
  if (!args.script.empty()) {
    std::ifstream in(args.script);
    if (!in) {
      std::fprintf(stderr, "segue view: %s: cannot read the script\n", args.script.c_str());
      return 2;
    }
    for (std::string line; std::getline(in, line);) a.script.push_back(line);
    a.show_hint = false;  // screenshots show the scene; "hint on" brings it back
  }
  auto last = std::chrono::steady_clock::now();
  std::vector<double> frame_ms;
  while (!glfwWindowShouldClose(a.window) && !a.quit) {
    const auto frame_start = std::chrono::steady_clock::now();
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = a.fixed_step ? 1.0 / 60 : std::min(0.1, std::chrono::duration<double>(now - last).count());
    last = now;
    run_frame(a, dt);
    if (args.stats) {
      glFinish();
      frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frame_start).count());
    }
    ++a.frame_count;
  }
  if (args.stats) print_frame_stats(a, args, frame_ms);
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
