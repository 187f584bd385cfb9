// The MPI layer of the domain decomposition (issue 21 section 1): ghost exchange of selected
// per-particle columns, particle migration between ranks, and the global reductions of a step
// (min of dt, OR of the health flags, sums of energies). Built as libseisph-mpi when CMake
// finds MPI (SEISPH_MPI), and into each CLI library, where core/cli/mpi/rank_comm.cpp gives
// it to the engine as a RankComm (`mpirun -np N seisph run`); the header does not include
// <mpi.h>.
//
// A rank's particles are columns of doubles (ParticleStore's layout), owned particles in
// [0, owned) and ghost slots after them, as decomp::RankPlan lays them out.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "seisph/decomposition.hpp"

namespace seisph::mpi {

/// MPI_Init_thread (MPI_THREAD_FUNNELED: OpenMP threads inside a rank, MPI calls from the
/// master thread) for the life of the object, MPI_Finalize at its end.
class Environment {
  public:
    Environment(int& argc, char**& argv);
    ~Environment();
    Environment(const Environment&) = delete;
    Environment& operator=(const Environment&) = delete;
};

/// A duplicate of MPI_COMM_WORLD, or of MPI_COMM_SELF (a one-rank serial reference) with
/// self_only (MPI must be initialised).
class Comm {
  public:
    explicit Comm(bool self_only = false);
    ~Comm();
    Comm(const Comm&) = delete;
    Comm& operator=(const Comm&) = delete;
    int rank() const;
    int size() const;

    /// Global reductions; every rank gets the result.
    double min(double v) const;  ///< the adaptive dt
    double max(double v) const;
    double sum(double v) const;  ///< energies (rank order of MPI's tree: equal to rounding)
    std::uint64_t sum(std::uint64_t v) const;
    bool any(bool v) const;                         ///< health flags
    std::vector<double> allgather(double v) const;  ///< e.g. each rank's weight, for rebalancing

    /// Ghost exchange: for each column (size >= plan.size()), the values of plan.send's
    /// owned particles go to their peers, and the values received fill the ghost slots.
    /// One message per peer with all columns packed.
    void exchange(const decomp::RankPlan& plan, std::span<double* const> columns) const;

    /// Migration: sends each particle to dest[i] (a rank) and receives the particles others
    /// send here; p keeps the particles that stay and the arrivals, sorted by id (so the order
    /// does not depend on where a particle came from). Returns how many left this rank.
    std::size_t migrate(struct Particles& p, std::span<const std::int32_t> dest) const;

    /// The ghost plan built across the ranks, without the global point set: each rank gives
    /// its owned particles (dim columns x[d][0..n), their ids), sends to every rank whose
    /// bounding box lies within w the particles that are within w of that box, and the receiver
    /// keeps those strictly within w of one of its own (a cell search, as decomp::halo) and
    /// tells the sender which. The result has decomp::rank_plan's layout: owned in the given
    /// order, ghost slots grouped by owner rank (ascending), ascending id within a group;
    /// `global` holds the ids. On the same partition it equals rank_plan of decomp::halo.
    decomp::RankPlan halo_plan(int dim, std::span<const double* const> x, std::size_t n,
                               std::span<const std::uint32_t> id, double w) const;

    /// RCB across the ranks without gathering the points: each rank gives its own (dim
    /// columns, optional weights); the cut tree is built level by level, each cut across the
    /// longest global extent of its node's points, at the data value whose plane (x < cut
    /// left) divides the node's weight nearest to the parts' proportion, found by a bisection
    /// on the bits of the coordinate with one vector allreduce a step. Ties are not split (a
    /// plane always): a degenerate set can leave a part empty. The result (tree, count and
    /// weight per part, owner of this rank's points) depends on the global set only, not on
    /// how it is spread over ranks (exactly so with integer weights).
    decomp::Decomposition rcb(int dim, std::span<const double* const> x, std::size_t n,
                              const double* weight, int parts) const;

    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

/// One rank's particles for migration: a stable id per particle and its columns (all the same
/// length as id; every rank carries the same number of columns).
struct Particles {
    std::vector<std::uint64_t> id;
    std::vector<std::vector<double>> column;
    std::size_t size() const { return id.size(); }
};

}  // namespace seisph::mpi
