// segue render: motion files to PNG, MP4 or GIF with no X server (EGL surfaceless).
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.h"
#include "options.h"
#include "progress.h"
#include "segue/archive/catalog.h"
#include "render_frames.h"
#include "retarget_to.h"
#include "segue/io/load.h"
#include "segue/view/offscreen.h"
#include "segue/base/text.h"

namespace segue::cli {
namespace fs = std::filesystem;
namespace {

struct RenderFlags {
  std::vector<std::string> in;
  OutputArg out;
  std::string frames, size = "640x360", camera = "track", mode = "solid", layout = "side", character;
  double fps = 0, yaw = 0.6, pitch = 0.3;
  bool no_shadow = false, no_grid = false, no_trajectory = false, no_contacts = false, show_skeleton = false;
};

// Long: the flags checked in the order --help lists them, then one call to render; each check is
// a line or two.
int run_render(const RenderFlags& f) {
  int w = 0, h = 0;
  if (auto sz = parse_size(f.size, 16, 8192))
    std::tie(w, h) = *sz;
  else
    return fail(sz.error().message, kUsage);
  if (const std::string e = output_extension(f.out.path(), {".png", ".mp4", ".gif"}, "render writes a PNG picture or an MP4 or GIF video"); !e.empty())
    return fail(e, kUsage);
  const std::string ext = lower_extension(f.out.path());
  CameraMode cm;
  if (f.camera == "track")
    cm = CameraMode::Track;
  else if (f.camera == "glue")
    cm = CameraMode::Glue;
  else if (f.camera == "fixed")
    cm = CameraMode::Fixed;
  else
    return fail("--camera: track, glue or fixed", kUsage);
  SceneOptions so;
  if (f.mode == "solid")
    so.mode = RenderMode::Solid;
  else if (f.mode == "lines")
    so.mode = RenderMode::Lines;
  else
    return fail("--mode: lines or solid", kUsage);
  so.trajectory = !f.no_trajectory;
  so.contacts = !f.no_contacts;
  so.skeleton = f.show_skeleton;
  std::optional<CharacterFile> who;
  if (!f.character.empty()) {
    auto c = load_character(f.character);
    if (!c) return fail(c.error().to_string());
    if (const std::string n = character_notice(*c, f.character); !n.empty()) std::fprintf(stderr, "segue: warning: %s\n", n.c_str());
    who = std::move(c).value();
  }
  std::vector<Character> cs;
  for (std::size_t i = 0; i < f.in.size(); ++i) {
    auto m = load_character(f.in[i]);
    if (!m) return fail(m.error().to_string());
    const std::string name = std::filesystem::path(f.in[i]).stem().string();
    if (who) {
      // The motion onto the character's skeleton, drawn with its meshes.
      std::vector<std::string> warnings;
      auto r = retarget_onto_character(m->skeleton, m->clip, f.in[i], f.character, *who, RetargetOptions{}, warnings);
      for (const auto& wmsg : warnings) std::fprintf(stderr, "segue: warning: %s\n", wmsg.c_str());
      if (!r) return fail(r.error().to_string());
      cs.push_back(Character::make(name, std::move(r->skeleton), std::move(r->clip), character_color(static_cast<int>(i)), who->meshes));
    } else {
      cs.push_back(Character::make(name, std::move(m->skeleton), std::move(m->clip), character_color(static_cast<int>(i)), std::move(m->meshes)));
    }
  }
  if (f.layout == "side")
    arrange_side_by_side(cs);
  else if (f.layout != "overlay")
    return fail("--layout: side or overlay", kUsage);
  const Character& c0 = cs.front();
  const int n = std::max(1, c0.clip.num_frames());
  int a = 0, b = n - 1;  // first and last frame drawn
  if (!f.frames.empty()) {
    auto range = parse_frames(f.frames, n);
    if (!range) return fail(f.in.front() + ": " + range.error().message, kUsage);
    a = range->first;
    b = range->second - 1;
  }
  if (ext == ".png") b = a;  // one picture: the first frame of the range
  auto off = OffscreenRenderer::create(w, h);
  if (!off) return fail(off.error().to_string(), kInternal);
  RenderSettings rs;
  rs.camera = cm;
  rs.scene = so;
  rs.style.shadow_on = !f.no_shadow;
  rs.style.grid_on = !f.no_grid;
  rs.yaw = f.yaw;
  rs.pitch = f.pitch;
  rs.fps = ext == ".png" ? 0 : f.fps;
  rs.first = a;
  rs.last = b;
  const double fps = f.fps > 0 ? f.fps : 1.0 / (c0.clip.frame_time() > 0 ? c0.clip.frame_time() : 1.0 / 30);
  std::optional<VideoWriter> video;
  if (ext != ".png") {
    auto v = VideoWriter::open(f.out.path(), w, h, fps);
    if (!v) return fail(v.error().to_string(), kUsage);
    video.emplace(std::move(v).value());
  }
  Progress bar("render", static_cast<std::size_t>(render_frame_count(cs, rs)), "frames");
  const auto t0 = std::chrono::steady_clock::now();
  auto drawn = render_frames(**off, cs, rs, [&](const Image& im, int) -> Status {
    Status st = video ? video->add(im.rgba) : write_png(f.out.path(), im);
    bar.advance();
    return st;
  });
  if (!drawn) return fail(drawn.error().to_string());
  const int count = *drawn;
  if (video)
    if (auto s = video->finish(); !s) return fail(s.error().to_string());
  bar.finish();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %s: %d frame%s at %dx%d (%s, %s camera) in %.2f s (%.0f frames/s)\n", f.out.path().c_str(), count, count == 1 ? "" : "s", w, h,
              f.mode.c_str(), f.camera.c_str(), secs, count / std::max(secs, 1e-9));
  return kOk;
}
}  // namespace

// Renders OUT_DIR/thumbs/<path>.png (160x90, the middle frame) for every readable file of the
// catalog whose thumbnail is missing or older than the file.
static int render_thumbnails(const std::string& root, const std::string& catalog, const std::string& out_dir) {
  auto entries = list_archive(catalog);
  if (!entries) return fail(entries.error().to_string());
  std::unique_ptr<OffscreenRenderer> off;
  int made = 0, failed = 0;
  Progress bar("thumbnails", entries->size(), "files");
  for (const CatalogEntry& e : *entries) {
    bar.advance();
    if (!e.error.empty() || e.frames < 1) continue;
    // A catalog's paths are relative and stay inside the archive: a crafted catalog's absolute or
    // "../" paths wrote PNGs wherever they pointed (archive index --html filters them too).
    const fs::path rel = fs::path(e.path).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") {
      ++failed;
      continue;
    }
    const fs::path src = fs::path(root) / rel, png = fs::path(out_dir) / "thumbs" / (rel.string() + ".png");
    std::error_code ec;
    if (fs::exists(png, ec) && fs::last_write_time(png, ec) >= fs::last_write_time(src, ec)) continue;  // up to date
    auto m = load_motion(src.string());
    if (!m) {
      ++failed;
      continue;
    }
    if (!off) {
      auto o = OffscreenRenderer::create(160, 90);
      if (!o) return fail(o.error().to_string(), kInternal);
      off = std::move(o).value();
    }
    std::vector<Character> cs{Character::make(e.path, std::move(m->motion.skeleton), std::move(m->motion.clip))};
    const int frame = cs[0].clip.num_frames() / 2;
    Camera cam = initial_camera(cs, CameraMode::Track, frame);
    SceneOptions so;
    so.trajectory = false;
    Image im;
    off->render(build_draw_list(cs, {frame}, so), cam, im);
    fs::create_directories(png.parent_path(), ec);
    if (write_png(png.string(), im).ok())
      ++made;
    else
      ++failed;
  }
  bar.finish();
  std::printf("%d thumbnails rendered%s\n", made, failed ? (", " + std::to_string(failed) + " failed").c_str() : "");
  return kOk;
}

void add_thumbnails_command(CLI::App& app, int& rc) {
  struct Args {
    std::string root, catalog, out_dir;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("thumbnails", "Thumbnails of a catalog's files for its HTML (run by segue archive index --html)");
  c->group("");  // hidden: an implementation detail of archive
  c->add_option("root", a->root)->required();
  c->add_option("catalog", a->catalog)->required();
  c->add_option("out_dir", a->out_dir)->required();
  c->callback([a, &rc] { rc = render_thumbnails(a->root, a->catalog, a->out_dir); });
}

void add_render_command(CLI::App& app, int& rc) {
  auto f = std::make_shared<RenderFlags>();
  auto* c = app.add_subcommand("render", "Render motion to PNG, MP4 or GIF without a display (EGL, Mesa's software renderer)");
  c->add_option("in", f->in, "Motion files (.bvh, .amc, .fbx, .glb, .gltf); several are drawn side by side or overlaid")->required()->check(CLI::ExistingFile);
  c->add_option("--character", f->character,
                "A character (.fbx, .glb, .gltf: its meshes; .bvh: its skeleton, as a mannequin): the motions are retargeted onto it (without it: each motion "
                "on its own skeleton)")
      ->check(CLI::ExistingFile);
  c->add_flag("--show-skeleton", f->show_skeleton, "Draw the skeleton as lines over the body (solid mode)");
  f->out.add(*c, "Output .png (one frame), .mp4 or .gif", false);
  c->add_option(
      "--frames", f->frames,
      "Frames A:B of the first motion (0-based, B exclusive; either may be left out; negative: from the end) or frame A (default: all; .png: the first)");
  c->add_option("--size", f->size, "WxH in pixels")->capture_default_str();
  c->add_option("--camera", f->camera, "track (follow the root), glue (stay, look at the root) or fixed (frame the whole motion)")->capture_default_str();
  c->add_option("--mode", f->mode, "lines (bones and joints) or solid (the shaded body: the character's meshes, else a mannequin made from the skeleton)")
      ->capture_default_str();
  c->add_option("--layout", f->layout, "side (side by side) or overlay, for several motions")->capture_default_str();
  c->add_option("--fps", f->fps, "Video frame rate (0: the motion's)")->check(frame_rate(true));
  c->add_option("--yaw", f->yaw, "Camera angle about the vertical, radians (0: looking along -Z)")->capture_default_str();
  c->add_option("--pitch", f->pitch, "Camera angle above the ground, radians")->capture_default_str();
  c->add_flag("--no-shadow", f->no_shadow, "No shadow");
  c->add_flag("--no-grid", f->no_grid, "No ground grid");
  c->add_flag("--no-trajectory", f->no_trajectory, "No root trajectory");
  c->add_flag("--no-contacts", f->no_contacts, "No foot contact markers");
  c->callback([f, &rc] { rc = run_render(*f); });
}

}  // namespace segue::cli
