#pragma once
// The pair scan spread over MPI ranks (Open MPI): blocks of rows are dealt round-robin, each rank
// scans its own, the root gathers the candidates, histograms and counts and writes the database.
// The result is the same database a single process writes (candidates are sorted after merging).
#include <memory>

#include "segue/database/database.h"

namespace segue::cli {

// nullptr with a message on stderr when segue was built without MPI.
std::unique_ptr<DistributedScan> make_mpi_scan();

}  // namespace segue::cli
