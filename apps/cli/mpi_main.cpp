// segue-mpi: `segue build --mpi` and `segue add --mpi` (Open MPI; helpers.h). mpirun starts
// `segue` on each rank, which hands over to this program in the same process.
#include "commands.h"
#include "run.h"

int main(int argc, char** argv) {
  using namespace segue::cli;
  constexpr AddCommands kCommands[] = {add_database_commands};
  return run_app(argc, argv, kCommands);
}
