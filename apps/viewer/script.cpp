// segue view: the --script actions and screenshots (app.h).
#include "app.h"

namespace segue::viewer {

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
    const double ft = a.chars.empty() ? 1.0 / 30 : selected(a).clip.frame_time();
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
    else if (arg == "build-options") a.open_build_options = v ? 1 : 0;  // the database panel's section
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

}  // namespace segue::viewer
