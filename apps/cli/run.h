#pragma once
// The command line shared by `segue` and its helper programs (helpers.h): one table of commands,
// each entry registering a command or a family of them on the app.
#include <CLI/CLI.hpp>

#include <span>

namespace segue::cli {

using AddCommands = void (*)(CLI::App& app, int& rc);

// How much freed memory the process keeps for reuse (base/allocator.h): batch commands up to
// 1 GiB; the interactive viewer 128 MiB (its frames reuse their buffers; a build's peak is given back).
enum class FreedMemory { Batch, Interactive };

// Parses and runs.
int run_app(int argc, char** argv, std::span<const AddCommands> commands, FreedMemory freed = FreedMemory::Batch);

// Before the first GL context of a program that draws: Mesa's software renderer (llvmpipe, what
// machines without a GPU run) with twice as many rasterizer threads as cores, at most 16, unless
// LP_NUM_THREADS is set. Its threads share the cores with the thread that feeds them; with two a
// core, a thread that waits for the core leaves the other's share of tiles to run: four Genos in
// the viewer on 2 cores took 15.7 ms a frame with 2 threads, 13.7 with 4 (docs/design_figures.md).
// No effect on GPU drivers.
void prefer_more_software_gl_threads();

}  // namespace segue::cli
