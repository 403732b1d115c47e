// segue._render: headless pictures of clips (EGL, Mesa's software renderer), as `segue render`
// draws them: to NumPy images (H x W x 3 uint8) or to .png, .mp4 and .gif files. A module of its
// own so that `import segue` loads no GL; segue.render() imports it on first use.
#include <cctype>
#include <filesystem>
#include <map>
#include <memory>

#include "common.h"
#include "render_frames.h"
#include "retarget_to.h"
#include "segue/view/image.h"
#include "segue/view/offscreen.h"
#include "segue/base/text.h"

namespace segue::python {
namespace {

// One renderer per picture size, made on first use (a context and its shaders take ~50 ms).
OffscreenRenderer& renderer(int w, int h) {
  static std::map<std::pair<int, int>, std::unique_ptr<OffscreenRenderer>> made;
  auto& r = made[{w, h}];
  if (!r) r = unwrap(OffscreenRenderer::create(w, h));
  return *r;
}

struct Look {
  int width = 640, height = 360;
  std::string camera = "track", mode = "solid", layout = "side", character;
  double yaw = 0.6, pitch = 0.3, fps = 0;
  bool shadow = true, grid = true, trajectory = true, contacts = true, skeleton = false;
};

std::vector<Character> characters_of(const py::object& clips, const Look& look) {
  std::vector<MotionPtr> list;
  if (py::isinstance<Motion>(clips))
    list.push_back(clips.cast<MotionPtr>());
  else
    for (py::handle h : clips) list.push_back(h.cast<MotionPtr>());
  if (list.empty()) raise("render: no clips given");
  std::optional<cli::CharacterFile> who;
  if (!look.character.empty()) who = unwrap(cli::load_character(look.character));
  std::vector<Character> cs;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Motion& m = *list[i];
    if (m.clip.num_frames() < 1) raise("render: clip '" + m.name + "' has no frames");
    if (who) {
      std::vector<std::string> warnings;
      auto r = unwrap(cli::retarget_onto(m.skeleton, m.clip, m.name, look.character, {}, {}, RetargetOptions{}, warnings));
      cs.push_back(Character::make(m.name, std::move(r.skeleton), std::move(r.clip), character_color(static_cast<int>(i)), who->meshes));
    } else {
      cs.push_back(Character::make(m.name, m.skeleton, m.clip, character_color(static_cast<int>(i))));
    }
  }
  if (look.layout == "side")
    arrange_side_by_side(cs);
  else if (look.layout != "overlay")
    raise("layout: side or overlay");
  return cs;
}

cli::RenderSettings settings_of(const Look& look, int first, int last) {
  cli::RenderSettings s;
  if (look.camera == "track")
    s.camera = CameraMode::Track;
  else if (look.camera == "glue")
    s.camera = CameraMode::Glue;
  else if (look.camera == "fixed")
    s.camera = CameraMode::Fixed;
  else
    raise("camera: track, glue or fixed");
  if (look.mode == "solid")
    s.scene.mode = RenderMode::Solid;
  else if (look.mode == "lines")
    s.scene.mode = RenderMode::Lines;
  else
    raise("mode: solid or lines");
  s.scene.trajectory = look.trajectory;
  s.scene.contacts = look.contacts;
  s.scene.skeleton = look.skeleton;
  s.style.shadow_on = look.shadow;
  s.style.grid_on = look.grid;
  s.yaw = look.yaw;
  s.pitch = look.pitch;
  s.fps = look.fps;
  s.first = first;
  s.last = last;
  return s;
}

void check_size(const Look& l) {
  if (l.width < 16 || l.height < 8 || l.width > 8192 || l.height > 8192) raise("width and height: 16..8192 and 8..8192 pixels");
}

py::array_t<std::uint8_t> rgb_of(const Image& im) {
  py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(im.height), static_cast<py::ssize_t>(im.width), py::ssize_t{3}});
  std::uint8_t* o = a.mutable_data();
  const std::size_t n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
  for (std::size_t k = 0; k < n; ++k) {
    o[3 * k] = im.rgba[4 * k];
    o[3 * k + 1] = im.rgba[4 * k + 1];
    o[3 * k + 2] = im.rgba[4 * k + 2];
  }
  return a;
}

// Frames (first, last) of the first clip: None is all of it; negative counts from the end.
std::pair<int, int> range_of(const py::object& frames, int n) {
  if (frames.is_none()) return {0, n - 1};
  int a = 0, b = n;
  if (py::isinstance<py::int_>(frames)) {
    a = frames.cast<int>();
    b = a + 1;
  } else {
    auto t = frames.cast<py::sequence>();
    if (t.size() != 2) raise("frames: (first, last) with last exclusive, or one frame");
    a = t[0].is_none() ? 0 : t[0].cast<int>();
    b = t[1].is_none() ? n : t[1].cast<int>();
  }
  if (a < 0) a += n;
  if (b < 0) b += n;
  if (a < 0 || a >= n || b <= a || b > n) raise("frames: out of the first clip's " + std::to_string(n) + " frames");
  return {a, b - 1};
}

Look look_of(int width, int height, const std::string& camera, const std::string& mode, const std::string& layout, const std::string& character, double yaw,
             double pitch, bool shadow, bool grid, bool trajectory, bool contacts, bool skeleton) {
  Look l{width, height, camera, mode, layout, character, yaw, pitch, 0, shadow, grid, trajectory, contacts, skeleton};
  check_size(l);
  return l;
}
}  // namespace
}  // namespace segue::python

PYBIND11_MODULE(_render, m) {
  namespace py = pybind11;
  using namespace segue;
  using namespace segue::python;
  register_error_translator(py::module_::import("segue._segue").attr("Error"));  // the Clip type is _segue's too
  m.doc() = "segue's headless renderer (EGL); use segue.render and segue.render_file";
  m.def(
      "render",
      [](const py::object& clips, int frame, int width, int height, const std::string& camera, const std::string& mode, const std::string& layout,
         const std::string& character, double yaw, double pitch, bool shadow, bool grid, bool trajectory, bool contacts, bool skeleton) {
        const Look look = look_of(width, height, camera, mode, layout, character, yaw, pitch, shadow, grid, trajectory, contacts, skeleton);
        std::vector<Character> cs = characters_of(clips, look);
        const int n = cs.front().clip.num_frames();
        const int f = frame < 0 ? frame + n : frame;
        if (f < 0 || f >= n) raise("frame " + std::to_string(frame) + ": the first clip has " + std::to_string(n) + " frames");
        const cli::RenderSettings s = settings_of(look, f, f);
        Image picture;
        {
          py::gil_scoped_release unlocked;
          auto drawn = cli::render_frames(renderer(width, height), cs, s, [&](const Image& im, int) -> Status {
            picture = im;
            return Ok{};
          });
          if (!drawn) throw Raised{drawn.error()};
        }
        return rgb_of(picture);
      },
      py::arg("clips"), py::arg("frame") = 0, py::kw_only(), py::arg("width") = 640, py::arg("height") = 360, py::arg("camera") = "track",
      py::arg("mode") = "solid", py::arg("layout") = "side", py::arg("character") = "", py::arg("yaw") = 0.6, py::arg("pitch") = 0.3, py::arg("shadow") = true,
      py::arg("grid") = true, py::arg("trajectory") = true, py::arg("contacts") = true, py::arg("skeleton") = false,
      "One frame of one or more clips (side by side, or layout='overlay') as an H x W x 3 uint8 array, drawn headless as `segue render` does.");
  m.def(
      "render_file",
      [](const py::object& clips, const std::string& path, const py::object& frames, double fps, int width, int height, const std::string& camera,
         const std::string& mode, const std::string& layout, const std::string& character, double yaw, double pitch, bool shadow, bool grid, bool trajectory,
         bool contacts, bool skeleton) {
        Look look = look_of(width, height, camera, mode, layout, character, yaw, pitch, shadow, grid, trajectory, contacts, skeleton);
        const std::string ext = lower_extension(path);
        if (ext != ".png" && ext != ".mp4" && ext != ".gif") raise("render_file writes .png (one frame), .mp4 or .gif", path);
        if (!(fps >= 0 && fps <= 1000)) raise("fps: 0 (the motion's) up to 1000");
        std::vector<Character> cs = characters_of(clips, look);
        auto [a, b] = range_of(frames, cs.front().clip.num_frames());
        if (ext == ".png") b = a;
        look.fps = fps;
        const cli::RenderSettings s = settings_of(look, a, b);
        const double dt = cs.front().clip.frame_time() > 0 ? cs.front().clip.frame_time() : 1.0 / 30;
        int count = 0;
        {
          py::gil_scoped_release unlocked;
          std::optional<VideoWriter> video;
          if (ext != ".png") video.emplace(unwrap(VideoWriter::open(path, width, height, fps > 0 ? fps : 1.0 / dt)));
          auto drawn =
              cli::render_frames(renderer(width, height), cs, s, [&](const Image& im, int) { return video ? video->add(im.rgba) : write_png(path, im); });
          if (!drawn) throw Raised{drawn.error()};
          if (video) check(video->finish());
          count = *drawn;
        }
        return count;
      },
      py::arg("clips"), py::arg("path"), py::kw_only(), py::arg("frames") = py::none(), py::arg("fps") = 0.0, py::arg("width") = 640, py::arg("height") = 360,
      py::arg("camera") = "track", py::arg("mode") = "solid", py::arg("layout") = "side", py::arg("character") = "", py::arg("yaw") = 0.6,
      py::arg("pitch") = 0.3, py::arg("shadow") = true, py::arg("grid") = true, py::arg("trajectory") = true, py::arg("contacts") = true,
      py::arg("skeleton") = false,
      "Render clips to .png (one frame), .mp4 or .gif (ffmpeg), written atomically; frames=(first, end) of the first clip. Returns the pictures drawn.");
}
