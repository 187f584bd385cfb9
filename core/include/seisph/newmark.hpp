// Newmark (1965) rigid sliding block: the permanent displacement of a slope mass that
// slides on a plane whenever the base acceleration exceeds its yield acceleration.
// Cross-check for SPH runs of shaken slopes (VERIFICATION.md A.4).
//
// Sign convention: a(t) is the base acceleration component that drives the block downslope
// relative to the base, i.e. positive when the inertial force -m a_base on the block points
// downslope. The block slides downslope only (one-way sliding): it starts when a > a_y,
// then its velocity relative to the base obeys dv/dt = a(t) - a_y until v returns to 0.
// Upslope sliding is ruled out, as for a slope whose upslope resistance is much larger.
#pragma once

#include <span>
#include <vector>

#include "seisph/motion.hpp"

namespace seisph {

struct NewmarkResult {
    double dt = 0;
    std::vector<double> v_rel;  ///< relative (downslope) velocity at the samples, m/s
    std::vector<double> d_rel;  ///< relative displacement at the samples, m
    /// d_rel at the last sample plus, where the block still slides there, the distance it
    /// needs to stop with the base at rest after the record: v^2 / (2 a_y).
    double d_permanent = 0;
    bool sliding_at_end = false;
    int episodes = 0;  ///< number of separate sliding episodes
};

/// Integrate the block for a(t) sampled at t_k = k dt, taken as piecewise linear between the
/// samples. Within each step the relative velocity is then an exact quadratic in time, so
/// the start of sliding (a = a_y) and its end (v = 0) are located exactly inside the step:
/// the only error is that of the linear interpolation of a(t). Requires a_y > 0, dt > 0.
NewmarkResult newmark_sliding_block(std::span<const double> a, double dt, double a_y);

/// Yield acceleration of a dry cohesionless infinite slope of angle alpha under horizontal
/// shaking (Kramer 1996, ch. 10; from the block's limit equilibrium with the horizontal
/// inertial force added): a_y = g tan(phi - alpha); 0 where phi <= alpha.
double yield_acceleration_horizontal(double phi, double alpha, double g = motion::kStandardGravity);
/// Yield acceleration for shaking parallel to the slope (Newmark 1965):
/// a_y = (FS - 1) g sin(alpha), FS the static factor of safety (tan phi / tan alpha, dry,
/// cohesionless); 0 where FS <= 1.
double yield_acceleration_parallel(double fs, double alpha, double g = motion::kStandardGravity);

}  // namespace seisph
