// segue-view: `segue view`, the interactive viewer (GLFW, ImGui, OpenGL; helpers.h).
#include "commands.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace segue::cli;
  constexpr AddCommands kCommands[] = {add_view_command};
  prefer_more_software_gl_threads();
  return run_app(argc, argv, kCommands, FreedMemory::Interactive);
}
