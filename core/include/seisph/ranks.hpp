// What the engine needs of the ranks a run is spread over (issue 21 section 1): the global
// reductions of a step, the ghost exchange, migration, the ghost plan and gathers to rank 0.
// The core has no MPI: the command line implements this over seisph::mpi::Comm
// (core/cli/mpi/rank_comm.cpp, built when CMake finds MPI) and hands it to Engine::distribute.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "seisph/decomposition.hpp"

namespace seisph {

/// One rank's particles on the move: a stable id each and their columns (all as long as id).
struct RankParticles {
    std::vector<std::uint64_t> id;
    std::vector<std::vector<double>> column;
};

class RankComm {
  public:
    virtual ~RankComm() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    virtual double min(double v) const = 0;
    virtual double max(double v) const = 0;
    virtual std::uint64_t sum(std::uint64_t v) const = 0;
    virtual bool any(bool v) const = 0;
    /// The ghost values of the given columns (seisph::mpi::Comm::exchange).
    virtual void exchange(const decomp::RankPlan& plan, std::span<double* const> columns) const = 0;
    /// Each particle to dest[i]; p keeps the arrivals and the stayers, sorted by id.
    virtual void migrate(RankParticles& p, std::span<const std::int32_t> dest) const = 0;
    /// The ghosts within w of this rank's n owned particles (seisph::mpi::Comm::halo_plan).
    virtual decomp::RankPlan halo_plan(int dim, std::span<const double* const> x, std::size_t n,
                                       std::span<const std::uint32_t> id, double w) const = 0;
    /// The bisection of every rank's points into `parts`, without gathering them
    /// (seisph::mpi::Comm::rcb: plane cuts; owner holds this rank's points' parts).
    virtual decomp::Decomposition rcb(int dim, std::span<const double* const> x, std::size_t n,
                                      int parts) const = 0;
    /// Every rank's values, concatenated in rank order, on rank 0 (empty elsewhere).
    virtual std::vector<double> gather(std::span<const double> v) const = 0;
    /// Rank 0's values on every rank.
    virtual void broadcast(std::vector<double>& v) const = 0;
    /// The (code, message) of the lowest rank whose code is not 0, on every rank; (0, "") when
    /// every code is 0. For a failure that one rank finds and every rank must report.
    virtual std::pair<int, std::string> first_error(int code, const std::string& message) const = 0;
};

}  // namespace seisph
