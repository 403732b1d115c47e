#include "commands.h"
namespace segue::cli { void add_plot_command(CLI::App&, int&) {} }
