// The roofline of the SPH step (issue 22 section 1): what this machine can do (a multiply-add
// loop for the floating-point peak, a STREAM-like triad for the memory bandwidth) and what a
// particle-step asks of it (floating-point operations and bytes, counted by hand from the pair
// loops of core/src/engine.cpp and the terms of sph_terms.hpp), so that `seisph bench` can say
// what fraction of each ceiling a configuration reaches.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace seisph::roofline {

/// The floating-point rate of this build on one core: independent multiply-add chains on
/// data in L1 (written so that the compiler vectorises them to the width this build targets),
/// the best of `repeats` runs of about `seconds` each. FLOP/s.
double peak_flops(double seconds = 0.3, int repeats = 3);
/// The same chains compiled without vectorisation: one double an instruction, the ceiling of
/// scalar code (the pair loops are scalar today).
double peak_flops_scalar(double seconds = 0.3, int repeats = 3);

/// A STREAM triad a = b + s c on three arrays of `n` doubles (far larger than the caches) on
/// `threads` OpenMP threads, the best of `repeats`: bytes/s counting 24 B per element (two
/// reads and a write; the write-allocate read is not counted, as in STREAM).
double triad_bandwidth(std::size_t n, int threads, int repeats = 5);

/// What one configuration of the step is.
struct StepConfig {
    int dimension = 2;
    bool artificial_stress = false;
    bool plastic = false;              ///< Drucker-Prager's return mapping (else linear elastic)
    bool gradient_correction = true;   ///< the correction matrix summed in the rates pass
    double pairs_per_particle = 20;    ///< neighbour-list entries per dynamic particle
    double in_support_fraction = 1.0;  ///< share of those inside the kernel's support
};

/// One line of the hand count: a term, where it is, and its operations.
struct Term {
    std::string name;
    std::string where;
    double flops = 0;  ///< per pair (per_pair) or per particle
    bool per_pair = true;
};

/// The hand count: every term of a step for this configuration (additions, subtractions,
/// multiplications, divisions and square roots count one operation each; a comparison none).
std::vector<Term> terms(const StepConfig& c);

/// Floating-point operations per particle-step: the per-pair terms times the pairs (those
/// outside the support pay only their distance in the forces pass) plus the per-particle ones.
double flops_per_particle_step(const StepConfig& c);

/// Bytes per particle-step moved to and from memory at the least: each array a pass reads or
/// writes, once per particle and pass (a neighbour's values assumed in cache: the particles are
/// stored in cell order), the neighbour lists (4 B an entry) and the forces pass's cached
/// kernel factor (4 B an entry) both ways. A lower bound on the traffic.
double bytes_per_particle_step(const StepConfig& c);

}  // namespace seisph::roofline
