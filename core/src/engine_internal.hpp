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
