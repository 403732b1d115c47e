#pragma once
// Helper programs. The commands that need libraries the core `segue` does not load live in programs
// of their own, found beside `segue` (the build tree) or in ../libexec/segue/ (an installed tree),
// the way git runs git-foo:
//   segue-render   render, and the archive's HTML thumbnails   OpenGL, EGL
//   segue-view     view                                         + GLFW, X11, ImGui
//   segue-mpi      build --mpi, add --mpi                       Open MPI
//   segue-scene-reader  no command: the library's Assimp reader for processes with threads
//                  (segue/io/scene.h), found by the library itself
// So `segue info` loads none of them. `segue` lists the helpers' commands in its help and hands
// each invocation over unchanged (same arguments, same environment, same process id: mpirun's
// ranks stay its ranks).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace segue::cli {

// Called first by every main: the arguments helpers are handed.
void remember_arguments(int argc, char** argv);

// The helper's path, or "" when it is not installed.
std::string helper_path(const std::string& name);

// Replaces this process by the helper with this process's own arguments (argv[1] on). Returns
// only when the helper cannot be run, with the message printed and the exit code to use.
int exec_helper(const std::string& name);

// Runs the helper with `args`, waits, and returns its exit code (-1 when it is not installed).
int run_helper(const std::string& name, const std::vector<std::string>& args);

// A subcommand of `segue` that hands everything after its name to `helper`. Its --help is the
// helper's own.
void add_helper_command(CLI::App& app, const std::string& name, const std::string& description, const std::string& helper, int& rc);

}  // namespace segue::cli
