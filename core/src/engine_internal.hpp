// What the engine's translation units (engine.cpp, engine_setup.cpp, engine_state.cpp,
// engine_plan.cpp) share and nothing else needs.
#pragma once

#include <chrono>

namespace seisph::detail {

using Clock = std::chrono::steady_clock;

/// Adds the seconds of its scope to `acc` (the per-phase timers of RunStats).
struct ScopedTimer {
    double& acc;
    Clock::time_point t0 = Clock::now();
    ~ScopedTimer() { acc += std::chrono::duration<double>(Clock::now() - t0).count(); }
};

}  // namespace seisph::detail

// ---- a run across MPI ranks (Engine::distribute, engine_ranks.cpp)

#include <string>
#include <vector>

#include "seisph/decomposition.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/ranks.hpp"

namespace seisph {

struct Engine::Ranks {
    RankComm* comm = nullptr;
    decomp::Decomposition cuts;  ///< the bisection at distribute(): owner_of for moved particles
    decomp::RankPlan plan;       ///< this rank's store: owned, then the ghosts, as plan lays them
    /// Per owned particle: a key whose order is the order in which one process holds the
    /// particles (the neighbour search's stable sort by cell, rebuild after rebuild), so that
    /// neighbour lists, and with them every pair sum, come out in the single-process order.
    std::vector<std::uint64_t> key;
    bool viewing = false;            ///< inside with_global_view (rank 0): act as one process
    std::vector<double> view_built;  ///< in the view: every particle's position at the rebuild
    bool state_synced = false;       ///< this step's ghost pos, vel, rho, stress are exchanged
    bool vel_synced = false;         ///< this step's kicked ghost velocities are exchanged
    RankReport report;               ///< seconds and balance (rank_report)
    bool active() const { return !viewing; }
};

template <class F>
void Engine::fail_together(bool bad, F&& fail) const {
    if (!dist_ || dist_->viewing) {
        if (bad) fail();
        return;
    }
    detail::ScopedTimer timer{dist_->report.reduce_s};
    if (!dist_->comm->any(bad)) return;
    int code = 0;
    std::string msg;
    if (bad) {
        try {
            fail();
        } catch (const DomainExitError& e) {
            code = 2, msg = e.what();
        } catch (const NumericalError& e) {
            code = 1, msg = e.what();
        }
    }
    const auto [c, m] = dist_->comm->first_error(code, msg);
    if (c == 2) throw DomainExitError(m);
    if (c == 1) throw NumericalError(m);
}

}  // namespace seisph
