// Verification initial conditions: velocity fields a case sets on its soil before the first step
// ([initial.pulse], [initial.cantilever_mode]). Pure functions of the positions.
#pragma once

#include "seisph/case.hpp"
#include "seisph/particles.hpp"

namespace seisph {

/// First bending mode of a clamped-free beam along x (Gray, Monaghan & Swift 2001, eq. 36):
/// v_y += A [M (cos kx - cosh kx) - N (sin kx - sinh kx)] / Q for x = X - clamp_x > 0, with
/// k = kL / length, kL = kCantileverFirstModeKL, M = sin kL + sinh kL, N = cos kL + cosh kL,
/// Q = 2 (cos kL sinh kL - sin kL cosh kL); the tip (x = L) moves at A.
double cantilever_mode_velocity(const InitialCase& in, double x);

/// Gaussian velocity pulse: v_axis += amplitude exp(-q^2 / 2), q = (x_axis - centre) / width.
double velocity_pulse(const InitialCase& in, double x_axis);

/// Add the case's initial velocity fields (cantilever mode, then pulse, where set) to every
/// particle of the store.
void apply_initial_velocity(ParticleStore& ps, const InitialCase& in);

}  // namespace seisph
