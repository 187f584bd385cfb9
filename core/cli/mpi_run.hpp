// `seisph run` under mpirun (issue 21 section 1): whether this process is an MPI rank, and MPI
// for the life of a run. Implemented in mpi/rank_comm.cpp when CMake finds MPI (SEISPH_MPI),
// else in mpi/no_mpi.cpp. MPI is initialised by the run command itself, after the case is read,
// so that only the process that finally runs it (after the executable's restart for a 3D
// case, front/seisph.cpp) ever initialises MPI.
#pragma once

#include <memory>

#include "seisph/ranks.hpp"

namespace seisph::cli {

/// The world size mpirun (Open MPI, PMIx, MPICH's Hydra) announced to this process in its
/// environment, 0 when it was not started by mpirun.
int mpirun_world_size();
/// This process's rank as mpirun announced it (0 without mpirun): before MPI is initialised.
int mpirun_world_rank();

/// MPI initialised (MPI_THREAD_FUNNELED) for the life of the object, MPI_COMM_WORLD as the
/// engine's RankComm.
class MpiSession {
  public:
    virtual ~MpiSession() = default;
    virtual RankComm& comm() = 0;
    /// End every rank at once (MPI_Abort), for a failure that only this rank met.
    [[noreturn]] virtual void abort(int code) = 0;
};

/// nullptr when this seisph was built without MPI.
std::unique_ptr<MpiSession> start_mpi();

}  // namespace seisph::cli
