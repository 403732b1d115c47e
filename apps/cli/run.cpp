#include "run.h"

#include <cstdio>
#include <exception>
#include <new>

#include "commands.h"
#include "helpers.h"
#include "segue/base/allocator.h"
#include "segue_version.h"

namespace segue::cli {

int run_app(int argc, char** argv, std::span<const AddCommands> commands, bool keep_freed_memory) {
  remember_arguments(argc, argv);
  if (keep_freed_memory) segue::keep_freed_memory();
  try {
    CLI::App app{"segue: read, convert and synthesize motion-capture data", "segue"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "segue " SEGUE_VERSION_STRING);
    app.footer("Exit codes: 0 ok, 1 usage, 2 bad input, 3 internal error.");
    int rc = kOk;
    for (const AddCommands add : commands) add(app, rc);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = app.exit(e);
      return code == 0 ? kOk : kUsage;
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
