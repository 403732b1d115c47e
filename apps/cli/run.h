#pragma once
// The command line shared by `segue` and its helper programs (helpers.h): one table of commands,
// each entry registering a command or a family of them on the app.
#include <CLI/CLI.hpp>

#include <span>

namespace segue::cli {

using AddCommands = void (*)(CLI::App& app, int& rc);

// Parses and runs. `keep_freed_memory`: batch commands reuse freed pages (base/allocator.h); the
// interactive viewer gives memory back.
int run_app(int argc, char** argv, std::span<const AddCommands> commands, bool keep_freed_memory = true);

}  // namespace segue::cli
