#include "run.h"
#include "segue/base/file.h"
#include "segue/base/text.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <thread>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <exception>
#include <new>

#include "commands.h"
#include "helpers.h"
#include "segue/base/allocator.h"
#include "segue/base/suggest.h"
#include "segue_version.h"

namespace segue::cli {

namespace {
// A list option's captured default is "[]": nothing worth showing in --help.
void hide_empty_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options())
    if (o->get_default_str() == "[]") o->default_str("");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) hide_empty_defaults(*sub);
}

std::string command_path(const CLI::App* c) {
  std::string out;
  for (; c; c = c->get_parent()) out = c->get_name() + (out.empty() ? "" : " " + out);
  return out;
}

bool has_option(const CLI::App& c, const std::string& token) {
  const bool is_long = token.rfind("--", 0) == 0;
  const std::string name = token.substr(is_long ? 2 : 1);
  for (const CLI::Option* o : c.get_options()) {
    const auto& names = is_long ? o->get_lnames() : o->get_snames();
    if (std::find(names.begin(), names.end(), name) != names.end()) return true;
    if (is_long && o->get_fnames().size() && std::find(o->get_fnames().begin(), o->get_fnames().end(), name) != o->get_fnames().end()) return true;
  }
  return false;
}

// After a parse error: the deepest command named on the line, and for each word that is neither
// one of its options nor one of its subcommands, the closest ones it has (hidden aliases left
// out). Returns that command, for "Run 'segue CMD --help'".
const CLI::App* explain(CLI::App& app, int argc, char** argv, std::string& hints) {
  CLI::App* cur = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string t = argv[i];
    if (t == "--") break;
    if (t.size() > 1 && t[0] == '-' && !std::isdigit(static_cast<unsigned char>(t[1])) && t[1] != '.') {
      const std::string name = t.substr(0, t.find('='));
      if (has_option(*cur, name)) continue;
      std::vector<std::string> flags;
      for (const CLI::Option* o : cur->get_options())
        if (!o->get_group().empty())
          for (const auto& l : o->get_lnames()) flags.push_back("--" + l);
      const std::string hint = did_you_mean(name, flags, "");
      hints += "  " + name + ": " + command_path(cur) + " has no such option" + hint + "\n";
      continue;
    }
    CLI::App* sub = nullptr;
    std::vector<std::string> names;
    for (CLI::App* c : cur->get_subcommands([](CLI::App*) { return true; })) {
      if (!c->get_group().empty()) names.push_back(c->get_name());
      if (c->check_name(t)) sub = c;
    }
    if (sub) {
      cur = sub;
    } else if (cur->get_require_subcommand_min() > 0 && !names.empty()) {
      const std::string hint = did_you_mean(t, names, "");
      hints += "  " + t + ": not a command of " + command_path(cur) + (hint.empty() ? " (its commands: " + name_list(names, 20) + ")" : hint) + "\n";
      break;
    }
  }
  return cur;
}
}  // namespace

namespace {
// stdout through printable() (base/text.h): names from files and databases are printed in many
// listings, and a crafted one must not reach the terminal with its escape sequences. Every
// command's stdout is text (none writes binary there). stderr stays raw: progress bars draw
// with CR, and error messages go through Error::to_string, which filters the same way.
struct Filter {
  unsigned char held = 0;
};
ssize_t filtered_write(void* cookie, const char* data, size_t n) {
  auto* f = static_cast<Filter*>(cookie);
  const std::string out = segue::printable(std::string_view(data, n), &f->held);
  return segue::write_all(1, out.data(), out.size()) ? static_cast<ssize_t>(n) : -1;
}
void filter_stdout() {
  static Filter filter;
  cookie_io_functions_t io{};
  io.write = filtered_write;
  FILE* f = ::fopencookie(&filter, "w", io);
  if (!f) return;
  std::setvbuf(f, nullptr, ::isatty(1) ? _IOLBF : _IOFBF, 1 << 16);
  stdout = f;
}
}  // namespace

void prefer_more_software_gl_threads() {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  ::setenv("LP_NUM_THREADS", std::to_string(std::min(16u, 2 * cores)).c_str(), /*overwrite=*/0);
}

int run_app(int argc, char** argv, std::span<const AddCommands> commands, FreedMemory freed) {
  remember_arguments(argc, argv);
  segue::keep_freed_memory(freed == FreedMemory::Batch ? std::size_t{1} << 30 : std::size_t{128} << 20);
  filter_stdout();
  try {
    CLI::App app{"segue: read, convert and synthesize motion-capture data", "segue"};
    app.require_subcommand(1);
    // Every --help shows each option's default, taken from the variable it sets (so from the
    // library's option structs where a command starts from one): no default is typed twice.
    app.option_defaults()->always_capture_default();
    app.set_version_flag("--version", "segue " SEGUE_VERSION_STRING);
    app.footer("Exit codes: 0 ok, 1 usage, 2 bad input, 3 internal error.");
    int rc = kOk;
    for (const AddCommands add : commands) add(app, rc);
    hide_empty_defaults(app);
    // A first word that is no command: said so, even when --help follows (`segue eval --help`
    // printed the top-level help and exited 0).
    if (argc > 1 && argv[1][0] != '-') {
      bool known = false;
      for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; })) known = known || c->check_name(argv[1]);
      if (!known) {
        std::string hints;
        explain(app, argc, argv, hints);
        std::fprintf(stderr, "segue: '%s' is not a command\n%sRun 'segue --help' for the commands.\n", argv[1], hints.c_str());
        return kUsage;
      }
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0 || dynamic_cast<const CLI::CallForHelp*>(&e) || dynamic_cast<const CLI::CallForAllHelp*>(&e)) {
        const int code = app.exit(e);
        return code == 0 ? kOk : kUsage;
      }
      std::string hints;
      const CLI::App* cmd = explain(app, argc, argv, hints);
      const std::string path = command_path(cmd);
      std::fprintf(stderr, "%s: %s\n%sRun '%s --help' for %s.\n", path.c_str(), e.what(), hints.c_str(), path.c_str(),
                   cmd == &app ? "the commands" : "its options");
      return kUsage;
    }
    // What a command printed must have reached its reader: `segue graph DB --json > /dev/full`
    // exited 0 with nothing written.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "segue: cannot write the output: %s\n", std::strerror(errno ? errno : EIO));
      return rc == kOk ? kInternal : rc;
    }
    return rc;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "segue: out of memory\n");
    return kInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "segue: internal error: %s\n", e.what());
    return kInternal;
  }
}

}  // namespace segue::cli
