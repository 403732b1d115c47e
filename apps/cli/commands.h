#pragma once
// Subcommands defined outside main.cpp. Each registers itself on `app` and stores its exit code
// in `rc` (0 ok, 1 usage, 2 bad input, 3 internal error).
#include <CLI/CLI.hpp>
#include <string>

namespace segue::cli {

enum Exit { kOk = 0, kUsage = 1, kBadInput = 2, kInternal = 3 };

void add_database_commands(CLI::App& app, int& rc);  // build, add, prune, graph, transitions
void add_plot_command(CLI::App& app, int& rc);       // plot
void add_synth_command(CLI::App& app, int& rc);      // synth
void add_export_command(CLI::App& app, int& rc);     // export
void add_render_command(CLI::App& app, int& rc);     // render (built with SEGUE_WITH_VIEW)
void add_view_command(CLI::App& app, int& rc);       // view (built with SEGUE_WITH_VIEWER)
// Renders OUT_DIR/thumbs/<path>.png (160x90, the middle frame) for every readable file of the
// catalog whose thumbnail is missing or older than the file (built with SEGUE_WITH_VIEW).
int render_thumbnails(const std::string& root, const std::string& catalog, const std::string& out_dir);

}  // namespace segue::cli
