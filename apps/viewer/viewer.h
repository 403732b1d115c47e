#pragma once
// segue view: the interactive viewer (Dear ImGui 1.86 + GLFW 3.3 + OpenGL 3.3 core). It uses the
// library's public API only: io (open files), view (camera, draw lists, renderer), graph
// (databases), synth (walks, plans, paths, steering), retarget (the convert panel).
#include <string>
#include <vector>

namespace segue::viewer {

struct ViewerArgs {
  std::vector<std::string> files;  // motions (.bvh, .amc) and databases (.db, .sqlite) to open
  std::string script;              // a file of actions (see viewer.cpp: run_script) for tests and demos
  std::string character;           // retarget every opened motion onto this character (.fbx, .glb, .bvh)
  int width = 1280, height = 720;
  bool fixed_step = false;  // advance 1/60 s per drawn frame instead of wall time (scripts)
  bool stats = false;       // print the mean and 95th-percentile frame time at exit
};

// Returns the process exit code: 0, or 2 when a script action failed.
int run_viewer(const ViewerArgs& args);

// The --script actions as a Markdown table (script.cpp's table; docs/viewer.md lists it).
std::string script_actions_markdown();

}  // namespace segue::viewer
