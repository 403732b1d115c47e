#pragma once
// Options and output helpers shared by the commands that read motion files.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>

#include "commands.h"  // exit codes
#include "segue/base/memory.h"
#include "retarget_to.h"  // with_mapping_hint
#include "segue/base/file.h"
#include "segue/io/load.h"
#include "segue/base/text.h"

namespace segue::cli {

// Says what went wrong on stderr ("segue: MESSAGE", or "segue COMMAND: MESSAGE") and returns the
// exit code to give (commands.h: 1 usage, 2 bad input).
inline int fail(const std::string& message, int code = kBadInput, const char* command = nullptr) {
  std::fprintf(stderr, "segue%s%s: %s\n", command ? " " : "", command ? command : "", message.c_str());
  return code;
}

// ---- One name per idea (docs/cli.md, "Names"): these helpers are the only places the shared
// options are declared, so every command spells and checks them alike.

// A number's check with a plain message: finite and > 0 (CLI::PositiveNumber prints the range
// of a double, a 300-digit number, when it refuses).
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        return end != s.c_str() && *end == 0 && std::isfinite(v) && v > 0 ? std::string() : "expected a number greater than 0, not '" + s + "'";
      },
      "> 0");
}
// Finite and within [lo, hi].
inline CLI::Validator within(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end != s.c_str() && *end == 0 && std::isfinite(v) && v >= lo && v <= hi) return "";
        char b[160];
        std::snprintf(b, sizeof b, "expected a number from %g to %g, not '%s'", lo, hi, s.c_str());
        return b;
      },
      "");
}

// A frame rate: > 0 and at most 1000 fps (a resample above that is a typo that would take the
// machine's memory: --fps 3e6 asks for 3 million frames per second of motion).
// `zero_keeps`: 0 is also taken (it keeps the input's rate).
inline CLI::Validator frame_rate(bool zero_keeps = false) {
  return CLI::Validator(
      [zero_keeps](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        // At least 1 (a frame time of at most 1 s, what a database stores; --fps 1e-300 wrote a BVH
        // no reader takes back), at most 1000.
        const bool ok = end != s.c_str() && *end == 0 && std::isfinite(v) && ((v >= 1 && v <= 1000) || (zero_keeps && v == 0));
        return ok ? std::string() : "expected frames per second from 1 to 1000" + std::string(zero_keeps ? " (or 0: the input's)" : "") + ", not '" + s + "'";
      },
      "");
}

// The target skeleton: --skeleton everywhere; --to, its name in map, retarget and build before
// 0.2, stays as a hidden alias.
inline CLI::Option* add_skeleton_option(CLI::App& c, std::string& value, const std::string& help) {
  auto* o = c.add_option("--skeleton", value, help);
  c.add_option("--to", value, "old name of --skeleton")->group("");
  return o;
}

// An output file: --out/-o everywhere. `positional`: the command also takes it as its last
// argument (convert, retarget), as it did before --out existed. `alias`: an older flag name kept
// hidden (export's --to).
struct OutputArg {
  std::string positional, flag;
  const std::string& path() const { return flag.empty() ? positional : flag; }
  void add(CLI::App& c, const std::string& help, bool as_positional, const char* alias = nullptr) {
    if (as_positional) c.add_option("out", positional, help + " (or --out)");
    auto* o = c.add_option("-o,--out", flag, help + (as_positional ? " (required, here or as the last argument)" : alias ? " (required)" : ""));
    if (alias) c.add_option(alias, flag, "old name of --out")->group("");
    if (!as_positional && !alias) o->required();  // else problem() says what is missing
  }
  // "" when exactly one output was given, else what is wrong.
  std::string problem() const {
    if (positional.empty() && flag.empty()) return "no output given: add --out FILE";
    if (!positional.empty() && !flag.empty()) return "two outputs given (" + positional + " and --out " + flag + "): give one";
    return "";
  }
};

// "" when `path` ends in one of `exts` (ASCII case-insensitive) and can be written (its folder
// exists and is writable), else the message: what the command writes and the endings it takes.
inline std::string output_extension(const std::string& path, std::initializer_list<const char*> exts, const std::string& writes) {
  const std::string low = ascii_lowercase(path);
  bool ok = false;
  std::string list;
  std::size_t k = 0;
  for (const char* e : exts) {
    const std::string ext = e;
    ok = ok || (low.size() > ext.size() && low.compare(low.size() - ext.size(), ext.size(), ext) == 0);
    list += (k == 0 ? "" : k + 1 == exts.size() ? " or " : ", ") + ext;
    ++k;
  }
  if (!ok) return path + ": " + writes + "; the output must end in " + list;
  if (auto s = check_output_path(path); !s) return s.error().to_string();
  return "";
}

// memory_budget_bytes and memory_problem: segue/base/memory.h.
// Bytes per frame and joint of a clip in memory and on its way out as BVH text (rotation and
// translation, the document's channels, the text): a planning figure, not an exact one.
inline constexpr double kBytesPerJointFrame = 4 * 7 * sizeof(double);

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
    app.add_option("--amc-fps", amc_fps, "Frame rate of AMC files, which do not store one (CMU: 120)")->check(positive());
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
    return Error("--frames " + text + ": selects no frames of a clip with frames 0.." + std::to_string(num_frames - 1) + " (" + std::to_string(num_frames) +
                 " frames)");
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
