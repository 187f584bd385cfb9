// Whether this process was started by mpirun (and which rank it is), from the launcher's
// environment: the same with and without an MPI build (a build without MPI refuses to run
// under mpirun rather than run N copies of the case).
#include <cstdlib>

#include "mpi_run.hpp"

namespace seisph::cli {

int mpirun_world_size() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
        if (const char* s = std::getenv(v)) return std::atoi(s);
    return std::getenv("PMIX_RANK") ? 1 : 0;
}

int mpirun_world_rank() {
    for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
        if (const char* s = std::getenv(v)) return std::atoi(s);
    return 0;
}

}  // namespace seisph::cli
