// seisph decompose: the on-paper figures of the MPI plan (issue 21 section 1). Generates a 3D
// slope-shaped particle set, decomposes it with seisph/decomposition.hpp for each rank count
// and prints the halo fraction, the message volume per step and the parallel efficiency a
// simple stated model predicts. No run, no MPI.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "seisph/decomposition.hpp"
#include "seisph/errors.hpp"
#include "seisph/output.hpp"

namespace seisph::cli {
namespace {

// The slope (z up): a 100 m x 50 m base 20 m thick, and on it a 20 m high 45-degree slope,
// crest plateau for x < 40 m, toe at x = 60 m. 150,000 m^3; dx = cbrt(150000 / N).
constexpr double kL = 100, kW = 50, kBase = 20, kRise = 20, kCrest = 40, kToe = 60;
constexpr double kVolume = kL * kW * kBase + kW * (kCrest * kRise + 0.5 * (kToe - kCrest) * kRise);

double surface(double x) {
    if (x <= kCrest) return kBase + kRise;
    if (x >= kToe) return kBase;
    return kBase + kRise * (kToe - x) / (kToe - kCrest);
}

struct Slope {
    double dx = 0;
    std::vector<float> c[3];
};

Slope make_slope(double n_target) {
    Slope s;
    s.dx = std::cbrt(kVolume / n_target);
    const long nx = std::lround(kL / s.dx), ny = std::lround(kW / s.dx);
    const std::size_t est = static_cast<std::size_t>(n_target * 1.02) + 1024;
    for (auto& v : s.c) v.reserve(est);
    for (long i = 0; i < nx; ++i) {
        const double x = (i + 0.5) * s.dx;
        const long nz =
            std::lround(std::floor(surface(x) / s.dx + 0.5));  // centres below the surface
        for (long j = 0; j < ny; ++j)
            for (long k = 0; k < nz; ++k) {
                s.c[0].push_back(static_cast<float>(x));
                s.c[1].push_back(static_cast<float>((j + 0.5) * s.dx));
                s.c[2].push_back(static_cast<float>((k + 0.5) * s.dx));
            }
    }
    return s;
}

std::string fmtd(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

int cmd_decompose(const std::vector<std::string>& args) {
    double particles = 1e7, halo_dx = 2.52, ns = 0, bandwidth = 0.4, latency = 2.0;
    double ns2d = 324, nbr2d = 0;
    std::vector<int> ranks = {64, 128, 256, 512, 1024};
    int threads = 0;
    po::options_description opts("decompose");
    opts.add_options()("particles", po::value(&particles), "particles of the slope (default 1e7)")(
        "ranks", po::value(&ranks)->multitoken(), "rank counts (default 64 128 256 512 1024)")(
        "halo", po::value(&halo_dx),
        "halo width in dx (default 2.52: support 2h + skin 0.1h, h = 1.2 dx)")(
        "ns-2d", po::value(&ns2d),
        "measured 2D cost, core-ns per particle-step (default 324: README bench, elastic, 10^6)")(
        "ns", po::value(&ns),
        "3D cost per particle-step (default: ns-2d scaled by the neighbour count)")(
        "bandwidth", po::value(&bandwidth), "network bandwidth per rank, GB/s (default 0.4)")(
        "latency", po::value(&latency), "latency per message, us (default 2)")(
        "threads", po::value(&threads), "OpenMP threads (default all)");
    po::positional_options_description pos;
    parse(args, opts, pos);
    if (!(particles >= 1000) || particles > 4e9)
        throw InputError("--particles " + fmtd("%g", particles) + ": between 1000 and 4e9");
    if (!(halo_dx > 0)) throw InputError("--halo must be positive");
    if (!(bandwidth > 0) || !(latency >= 0) || !(ns2d > 0) || ns < 0)
        throw InputError("--bandwidth, --ns-2d must be positive, --latency and --ns not negative");
    for (const int r : ranks)
        if (r < 1) throw InputError("--ranks: " + std::to_string(r) + " is not a rank count");
    set_threads(threads);

    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    const Slope s = make_slope(particles);
    const std::size_t n = s.c[0].size();
    const double t_gen = std::chrono::duration<double>(Clock::now() - t0).count();
    decomp::Points<float> pts;
    pts.dim = 3;
    pts.n = n;
    for (int d = 0; d < 3; ++d) pts.x[d] = s.c[d].data();
    const double w = halo_dx * s.dx;

    // Neighbours within the halo width of a lattice point (the pair loop's list length):
    // counted on the lattice, in 2D and 3D, for the 3D cost estimate.
    auto count_nbrs = [&](int dim) {
        const int m = static_cast<int>(std::ceil(halo_dx));
        long c = 0;
        for (int i = -m; i <= m; ++i)
            for (int j = -m; j <= m; ++j)
                for (int k = (dim == 3 ? -m : 0); k <= (dim == 3 ? m : 0); ++k) {
                    const double r2 = i * i + j * j + k * k;
                    if (r2 > 0 && r2 < halo_dx * halo_dx) ++c;
                }
        return static_cast<double>(c);
    };
    nbr2d = count_nbrs(2);
    const double nbr3d = count_nbrs(3);
    if (ns == 0) ns = ns2d * nbr3d / nbr2d;

    // Fields one step exchanges (3D, doubles), from the pair loops of core/src/engine.cpp:
    // before the forces pos 3 + vel 3 + rho 1 + stress 6; before the rates vel 3.
    constexpr int kBytesA = 8 * (3 + 3 + 1 + 6), kBytesB = 8 * 3;
    constexpr int kBytesStep = kBytesA + kBytesB;

    std::cout << "seisph decompose: a 3D slope (" << kL << " x " << kW << " m, base " << kBase
              << " m, a " << kRise << " m 45-degree slope), " << n
              << " particles at dx = " << fmtd("%.4g", s.dx)
              << " m (float coordinates), generated in " << fmtd("%.1f", t_gen) << " s; halo width "
              << halo_dx << " dx = " << fmtd("%.4g", w) << " m; " << omp_get_max_threads()
              << " threads\n";
    std::cout << "Exchanged per ghost and step: " << kBytesA
              << " B before the forces (pos, vel, rho, stress) + " << kBytesB
              << " B before the rates (vel) = " << kBytesStep << " B\n";
    std::cout << "Model: compute " << fmtd("%.0f", ns) << " core-ns per particle-step (the 2D "
              << ns2d << " ns x " << nbr3d << " / " << nbr2d
              << " neighbours within the halo width, 3D / 2D), one core per rank; per step two "
                 "exchanges, each one message per neighbour rank at "
              << latency << " us latency plus its bytes at " << bandwidth
              << " GB/s per rank (send or receive, the larger), not overlapped; two allreduces "
                 "(dt, health) of "
              << latency
              << " us x log2(ranks); efficiency = (N x cost / ranks) / (slowest rank's "
                 "compute + communication)\n\n";
    std::cout << "| ranks | particles/rank | imbalance | halo fraction mean | max | neighbour "
                 "ranks mean | max | MB per step (all ranks) | max per rank (MB) | compute ms | "
                 "comm ms | efficiency | decompose s | halo s |\n";
    std::cout << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const int P : ranks) {
        if (static_cast<std::size_t>(P) > n) throw InputError("--ranks: more ranks than particles");
        t0 = Clock::now();
        const decomp::Decomposition d = decomp::rcb(pts, P);
        const double t_rcb = std::chrono::duration<double>(Clock::now() - t0).count();
        t0 = Clock::now();
        const decomp::Halo h = decomp::halo(pts, d, w);
        const double t_halo = std::chrono::duration<double>(Clock::now() - t0).count();
        std::vector<double> sent(P, 0), nb_out(P, 0), nb_in(P, 0);
        for (const auto& m : h.messages) sent[m.from] += m.count, ++nb_out[m.from], ++nb_in[m.to];
        double fsum = 0, fmax = 0, nsum = 0, nmax = 0, worst = 0, comp_max = 0, comm_max = 0;
        const double lg = std::ceil(std::log2(std::max(P, 2)));
        for (int p = 0; p < P; ++p) {
            const double own = static_cast<double>(d.count[p]),
                         gh = static_cast<double>(h.ghosts(p));
            const double f = gh / own;
            fsum += f, fmax = std::max(fmax, f);
            const double nbm = std::max(nb_out[p], nb_in[p]);
            nsum += nb_in[p], nmax = std::max(nmax, nbm);
            const double comp = own * ns * 1e-9;
            const double bytes = std::max(sent[p], gh);  // ghosts sent or received
            const double comm = 2 * nbm * latency * 1e-6 + bytes * kBytesStep / (bandwidth * 1e9) +
                                2 * lg * latency * 1e-6;
            if (comp + comm > worst) worst = comp + comm, comp_max = comp, comm_max = comm;
        }
        const double ideal = static_cast<double>(n) * ns * 1e-9 / P;
        std::cout << "| " << P << " | " << fmtd("%.3g", double(n) / P) << " | "
                  << fmtd("%.4f", d.imbalance()) << " | " << fmtd("%.3f", fsum / P) << " | "
                  << fmtd("%.3f", fmax) << " | " << fmtd("%.1f", nsum / P) << " | " << nmax << " | "
                  << fmtd("%.4g", double(h.index.size()) * kBytesStep / 1e6) << " | "
                  << fmtd("%.3g", *std::max_element(sent.begin(), sent.end()) * kBytesStep / 1e6)
                  << " | " << fmtd("%.4g", comp_max * 1e3) << " | " << fmtd("%.3g", comm_max * 1e3)
                  << " | " << fmtd("%.3f", ideal / worst) << " | " << fmtd("%.1f", t_rcb) << " | "
                  << fmtd("%.1f", t_halo) << " |\n"
                  << std::flush;
    }
    std::cout << "\npeak memory " << fmtd("%.2f", static_cast<double>(peak_rss_bytes()) / (1 << 30)) << " GiB\n";
    return 0;
}

}  // namespace
SEISPH_COMMAND("decompose", 65,
               "decompose [--particles N] [--ranks R...] [--bandwidth GB/s] [--latency us]\n"
               "                                         halo fraction, message volume and "
               "predicted efficiency of an MPI run",
               cmd_decompose);
}  // namespace seisph::cli
