#pragma once
// Options and output helpers shared by the commands that read motion files.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

#include "segue/io/load.h"

namespace segue::cli {

// Options every command that reads motion files shares.
struct ReadFlags {
  std::string offset_mode = "auto";
  std::string asf;
  double amc_fps = 120;
  bool accept_mismatch = false;

  void add(CLI::App& app) {
    app.add_option("--offset-mode", offset_mode, "How BVH position channels combine with OFFSET: auto (decide from the data), add, replace")
        ->check(CLI::IsMember({"auto", "add", "replace"}));
    app.add_option("--asf", asf, "ASF skeleton for an AMC file (default: <subject>.asf beside it)");
    app.add_option("--amc-fps", amc_fps, "Frame rate of AMC files, which do not store one (CMU: 120)")->check(CLI::PositiveNumber);
    app.add_flag("--accept-frame-count-mismatch", accept_mismatch, "Warn instead of failing when a BVH 'Frames:' count disagrees with its data");
  }
  LoadOptions options() const {
    LoadOptions o;
    o.offset_mode = *offset_mode_from_name(offset_mode);
    o.asf_path = asf;
    o.amc_frame_time = 1.0 / amc_fps;
    o.bvh.accept_frame_count_mismatch = accept_mismatch;
    return o;
  }
};

inline void print_warnings(const LoadedMotion& m) {
  for (const auto& w : m.warnings) std::fprintf(stderr, "segue: warning: %s\n", w.c_str());
}

inline std::string fmt_double(double v, int prec = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

}  // namespace segue::cli
