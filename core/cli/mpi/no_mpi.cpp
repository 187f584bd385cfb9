// A seisph built without MPI (SEISPH_MPI off, or no MPI found): no ranks.
#include "../mpi_run.hpp"

namespace seisph::cli {

std::unique_ptr<MpiSession> start_mpi() {
    return nullptr;
}

}  // namespace seisph::cli
