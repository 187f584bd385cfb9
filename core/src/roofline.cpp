// The roofline of the SPH step (seisph/roofline.hpp): the machine's ceilings, measured, and the
// step's operations and bytes, counted by hand from core/src/engine.cpp (forces(), rates()) and
// core/include/seisph/sph_terms.hpp. The counts follow the code line by line; where the compiler
// folds a constant (the eq. 11 factor bf = 1 without fixity, the corrected-stress term t = 0
// without momentum_correction) the folded form is counted. README ("Roofline") gives the table.
#include "seisph/roofline.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <memory>

namespace seisph::roofline {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Independent chains x = x * m + a, two operations each and no dependence between chains, in
// a local array the compiler keeps in registers: enough chains to hide the operations' latency,
// few enough not to spill (x86-64 has 16 vector registers). The vector form: 24 chains, which
// the compiler packs at the build's vector width; the scalar form: 12, one double an
// instruction (the ceiling of code that is not vectorised, as the pair loops are today).
template <int N>
inline double chains(double* x, double m, double a, long iterations) {
    double y[N];
    for (int k = 0; k < N; ++k) y[k] = x[k];
    for (long it = 0; it < iterations; ++it)
        for (int k = 0; k < N; ++k) y[k] = y[k] * m + a;
    double s = 0;
    for (int k = 0; k < N; ++k) x[k] = y[k], s += y[k];
    return s;
}

constexpr int kVectorChains = 24, kScalarChains = 12;

double fma_chains(double* x, double m, double a, long iterations) {
    return chains<kVectorChains>(x, m, a, iterations);
}

__attribute__((optimize("no-tree-vectorize", "no-tree-slp-vectorize"))) double fma_chains_scalar(
    double* x, double m, double a, long iterations) {
    return chains<kScalarChains>(x, m, a, iterations);
}

double measure(double (*kernel)(double*, double, double, long), int n_chains, double seconds,
               int repeats) {
    // m < 1 and a small: the chains converge to a / (1 - m) and stay normal numbers.
    volatile double vm = 0.999999, va = 1e-7;
    alignas(64) double x[kVectorChains];  // the longer of the two kernels' chains
    for (int k = 0; k < kVectorChains; ++k) x[k] = 1.0 + k * 1e-3;
    volatile double sink = 0;
    // Calibrate the iteration count to about 50 ms.
    long iterations = 1 << 16;
    for (;;) {
        const auto t0 = Clock::now();
        sink = sink + kernel(x, vm, va, iterations);
        if (seconds_since(t0) > 0.05 || iterations > (1L << 40)) break;
        iterations *= 4;
    }
    double best = 0;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        double t = 0;
        long done = 0;
        do {
            sink = sink + kernel(x, vm, va, iterations);
            done += iterations;
            t = seconds_since(t0);
        } while (t < seconds);
        best = std::max(best, 2.0 * n_chains * static_cast<double>(done) / t);
    }
    (void)sink;
    return best;
}

}  // namespace

double peak_flops(double seconds, int repeats) {
    return measure(fma_chains, kVectorChains, seconds, repeats);
}

double peak_flops_scalar(double seconds, int repeats) {
    return measure(fma_chains_scalar, kScalarChains, seconds, repeats);
}

double triad_bandwidth(std::size_t n, int threads, int repeats) {
    std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
    const long ln = static_cast<long>(n);
    // First touch on the threads that use the data (NUMA placement as in STREAM).
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long i = 0; i < ln; ++i) a[i] = 0.0, b[i] = 1.0, c[i] = 2.0;
    volatile double vs = 3.0;
    const double s = vs;
    double best = 0;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
#pragma omp parallel for num_threads(threads) schedule(static)
        for (long i = 0; i < ln; ++i) a[i] = b[i] + s * c[i];
        const double t = seconds_since(t0);
        best = std::max(best, 24.0 * static_cast<double>(n) / t);
    }
    volatile double sink = a[n / 2];
    (void)sink;
    return best;
}

std::vector<Term> terms(const StepConfig& c) {
    const bool d3 = c.dimension == 3;
    std::vector<Term> t;
    // ---- forces(), per pair inside the support (paper eq. 5)
    t.push_back({"distance x_i - x_j, r^2", "forces", d3 ? 3.0 + 5.0 : 2.0 + 3.0});
    t.push_back({"r = sqrt(r^2)", "forces", 1});
    // F(r) = sigma dW/dq(r / h) / (h r): r / h, the spline's branch (at most 4), three more
    t.push_back({"kernel factor F(r)", "forces", 8});
    t.push_back({"grad W = x_ij F, v_ij . x_ij", "forces", d3 ? 3.0 + 8.0 : 2.0 + 5.0});
    t.push_back({"1 / rho_j^2", "forces", 2});
    // Monaghan's Pi_ij, 11 operations for an approaching pair, none otherwise: half the pairs
    t.push_back({"artificial viscosity (half the pairs approach)", "forces", 0.5 * 11});
    t.push_back({"pair tensor sigma_i / rho_i^2 + sigma_j / rho_j^2", "forces", d3 ? 18.0 : 8.0});
    if (c.artificial_stress)
        // f^n from the table (5); T += f^n (R_i + R_j): 2D 3 sums, 3 products, 4 additions
        t.push_back(
            {"artificial stress f^n (R_i + R_j)", "forces", d3 ? 5.0 + 6 + 9 + 9 : 5.0 + 10});
    t.push_back({"momentum a_i += m_j (T grad W - Pi grad W)", "forces", d3 ? 30.0 : 16.0});
    // ---- rates(), per pair (paper eq. 4 and the velocity gradient), all list entries
    t.push_back({"V_j = m_j / rho_j, x_ij, grad W, v_i - v_j", "rates", d3 ? 10.0 : 7.0});
    t.push_back({"continuity V_j v_ij . grad W", "rates", d3 ? 7.0 : 5.0});
    t.push_back({"velocity gradient -V_j v_ij (x) grad W", "rates", d3 ? 27.0 : 12.0});
    if (c.gradient_correction)
        t.push_back({"correction matrix -V_j x_ij (x) grad W", "rates", d3 ? 27.0 : 12.0});
    // ---- per particle
    t.push_back({"1 / rho_i^2, sigma_i / rho_i^2, gravity", "forces", d3 ? 14.0 : 8.0, false});
    t.push_back({"rho_i times the divergence", "rates", 1, false});
    if (c.gradient_correction)
        // invert C (2D: 7; 3D: cofactors and determinant, about 40), L = L~ C^-1 (12; 45)
        t.push_back({"invert C, L = L~ C^-1", "rates", d3 ? 85.0 : 19.0, false});
    // The constitutive update (plugins/constitutive): D and W from L, the Jaumann rate, Hooke's
    // law, the stress integrated; Drucker-Prager adds the invariants, the yield function and
    // the return to the cone (counted as if every particle returns: an upper bound).
    t.push_back({c.plastic ? "Drucker-Prager update with its return" : "linear elastic update",
                 "constitutive", c.plastic ? (d3 ? 150.0 : 85.0) : (d3 ? 70.0 : 35.0), false});
    if (c.artificial_stress)
        // 2D: the algebraic principal stresses (sph::gray_artificial_stress), about 20;
        // 3D: a 3x3 symmetric eigen-decomposition (Eigen), of the order of 300
        t.push_back({"artificial stress R_i", "stabilisation", d3 ? 300.0 : 20.0, false});
    t.push_back({"kick v += dt a", "integration", d3 ? 6.0 : 4.0, false});
    t.push_back({"drift x += dt v, rho += dt drho", "integration", d3 ? 8.0 : 6.0, false});
    t.push_back({"time step: |v|^2, |a|^2", "time_step", d3 ? 10.0 : 6.0, false});
    return t;
}

double flops_per_particle_step(const StepConfig& c) {
    const bool d3 = c.dimension == 3;
    const double outside_cost = d3 ? 8.0 : 5.0;  // a pair beyond the support: its distance only
    double forces_pair = 0, rates_pair = 0, particle = 0;
    for (const Term& t : terms(c)) {
        if (!t.per_pair)
            particle += t.flops;
        else if (t.where == "forces")
            forces_pair += t.flops;
        else
            rates_pair += t.flops;
    }
    const double inside = c.pairs_per_particle * c.in_support_fraction;
    const double outside = c.pairs_per_particle - inside;
    return inside * forces_pair + outside * outside_cost + c.pairs_per_particle * rates_pair +
           particle;
}

double bytes_per_particle_step(const StepConfig& c) {
    const double d = c.dimension, vec = 8 * d, stress = 8.0 * (c.dimension == 3 ? 6 : 4),
                 art = 8.0 * (c.dimension == 3 ? 6 : 3), grad = 8.0 * d * d;
    const double lists = 4 * c.pairs_per_particle;  // neighbour indices, 4 B an entry
    const double pf = 4 * c.pairs_per_particle;     // the cached kernel factor (float)
    // forces: x, v, rho, m, stress (+ R), kind, offset, the list; writes a and F
    double b =
        vec + vec + 8 + 8 + stress + 1 + 4 + lists + (c.artificial_stress ? art : 0) + pf + vec;
    // rates: x, v, m, rho, kind, offset, the list, F; writes drho and L
    b += vec + vec + 8 + 8 + 1 + 4 + lists + pf + 8 + grad;
    // constitutive: reads L, reads and writes the stress (and eps_p)
    b += grad + 2 * stress + (c.plastic ? 16 : 0);
    // artificial stress: stress and rho in, R out
    if (c.artificial_stress) b += stress + 8 + art;
    // kick: a, v in, v out; drift: x, v, rho, drho in, x and rho out
    b += 3 * vec + (2 * vec + vec + 2 * 8 + 8);
    return b;
}

}  // namespace seisph::roofline
