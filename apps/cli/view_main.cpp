// segue-view: `segue view`, the interactive viewer (GLFW, ImGui, OpenGL; helpers.h).
#include "commands.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace segue::cli;
  constexpr AddCommands kCommands[] = {add_view_command};
  // The viewer keeps the allocator's default and gives memory back.
  return run_app(argc, argv, kCommands, /*keep_freed_memory=*/false);
}
