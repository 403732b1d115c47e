// segue view: the interactive viewer (apps/viewer).
#include <cstdio>
#include <memory>

#include "../viewer/viewer.h"
#include "commands.h"
#include "options.h"

namespace segue::cli {

void add_view_command(CLI::App& app, int& rc) {
  struct Flags {
    viewer::ViewerArgs args;
    std::string size = "1280x720";
    bool list_actions = false;
  };
  auto f = std::make_shared<Flags>();
  auto* c = app.add_subcommand("view", "Open the viewer: play, compare, convert motions; build on a database: choose transitions, sketch paths, steer");
  c->add_option("files", f->args.files, "Motions (.bvh, .amc), characters (.fbx, .glb, .gltf) and motion databases (.db, .sqlite) to open");
  c->add_option(
       "--character", f->args.character,
       "Retarget every motion opened onto this character (.fbx, .glb, .gltf: drawn with its meshes; .bvh: its skeleton) (without it: each on its own skeleton)")
      ->check(CLI::ExistingFile);
  c->add_option("--script", f->args.script,
                "Run a file of viewer actions (open, play, camera, mode, panel, choose, path, steer, screenshot, quit); without it the viewer is interactive");
  c->add_option("--size", f->size, "Window size WxH")->capture_default_str();
  c->add_flag("--fixed-step", f->args.fixed_step, "Advance 1/60 s per drawn frame (scripts do)");
  c->add_flag("--stats", f->args.stats, "Print frame times at exit");
  c->add_flag("--list-actions", f->list_actions, "Print the --script actions (a Markdown table, as docs/viewer.md lists them) and exit");
  c->callback([f, &rc] {
    if (f->list_actions) {
      std::printf("%s", viewer::script_actions_markdown().c_str());
      rc = kOk;
      return;
    }
    auto size = parse_size(f->size, 64, 16384);
    if (!size) {
      std::fprintf(stderr, "segue: %s\n", size.error().message.c_str());
      rc = kUsage;
      return;
    }
    std::tie(f->args.width, f->args.height) = *size;
    rc = viewer::run_viewer(f->args);
  });
}

}  // namespace segue::cli
