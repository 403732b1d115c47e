#pragma once
// Options and output helpers shared by the commands that read motion files.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <utility>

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

// The one --frames grammar of every command: "A:B" selects frames A to B-1 (0-based, B
// exclusive), either side may be left out (the start, the end), negative numbers count from the
// end ("10:-10"); "A" alone selects frame A. Returns [first, last); an empty selection, or one
// outside the clip's frames, is an error naming them.
inline Result<std::pair<int, int>> parse_frames(const std::string& text, int num_frames) {
  const auto number = [num_frames](const std::string& t, int empty, int& out) {
    if (t.empty()) {
      out = empty;
      return true;
    }
    try {
      std::size_t used = 0;
      const long long v = std::stoll(t, &used);
      if (used != t.size() || v < -(1LL << 30) || v > (1LL << 30)) return false;
      out = static_cast<int>(v < 0 ? num_frames + v : v);
      return true;
    } catch (...) {
      return false;
    }
  };
  const auto colon = text.find(':');
  int a = 0, b = 0;
  const bool ok = colon == std::string::npos ? number(text, 0, a) && !text.empty() && (b = a + 1, true)
                                             : number(text.substr(0, colon), 0, a) && number(text.substr(colon + 1), num_frames, b);
  if (!ok) return Error("--frames " + text + ": expected A:B (first frame, one past the last; either may be left out or negative) or A");
  if (a < 0 || b > num_frames || a >= b)
    return Error("--frames " + text + ": selects no frames of a clip with frames 0.." + std::to_string(num_frames - 1) + " (" + std::to_string(num_frames) + " frames)");
  return std::pair<int, int>{a, b};
}

// The one --size grammar: "WxH" in pixels, each within [min, max].
inline Result<std::pair<int, int>> parse_size(const std::string& text, int min, int max) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < min || h < min || w > max || h > max)
    return Error("--size " + text + ": expected WxH, " + std::to_string(min) + ".." + std::to_string(max) + " each (e.g. 1280x720)");
  return std::pair<int, int>{w, h};
}

}  // namespace segue::cli
