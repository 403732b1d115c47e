// segue-render: `segue render` and the archive's thumbnails, the commands that need OpenGL and
// EGL (helpers.h). Run through `segue render ...`; runs on its own just the same.
#include "commands.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace segue::cli;
  constexpr AddCommands kCommands[] = {add_render_command, add_thumbnails_command};
  prefer_more_software_gl_threads();
  return run_app(argc, argv, kCommands);
}
