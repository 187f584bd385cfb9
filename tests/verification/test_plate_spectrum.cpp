// The oscillating plate's spatial operator alone: the discrete stiffness matrix of the clamped
// plate (H/dx = 10, no artificial stress, viscosity or XSPH) built column by column, and its
// first bending period from the eigenproblem K u = omega^2 M u, against the Euler-Bernoulli
// closed form of VERIFICATION.md A.5 (0.2541 s; Timoshenko with kappa = 5/6 and rotary inertia
// is 0.96 % longer, 0.2565 s). This separates what the kernel-gradient operator gets wrong from
// what the time-domain run adds (tests/verification/test_soil.cpp, over 0.4 s: 0.2709 s, +6.6 %
// with the shipped consistent artificial stress; 0.2752 s, +8.3 % with Gray's form).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "run_case.hpp"
#include "seisph/case.hpp"
#include "seisph/registry.hpp"

using namespace seisph;

namespace {
struct Spectrum {
    double period = 0;     ///< of the eigenmode closest to the Euler-Bernoulli mode shape (s)
    double share = 0;      ///< that mode's share of the mode shape (|projection|^2 / |b|^2)
    double asymmetry = 0;  ///< |K - K^T| / |K|
    int negative = 0;      ///< negative eigenvalues of the symmetric part
};

// Column k of K: a unit velocity on degree of freedom k for dt = 1e-9 s gives the stress
// dt D : eps(e_k); one more step from rest turns that stress into forces, K e_k = -m a / dt.
Spectrum plate_spectrum() {
    Registry reg;
    test::use_build_plugins(reg);
    std::ifstream f("configs/verification/oscillating_plate.toml");
    REQUIRE(f.good());
    std::stringstream text;
    text << f.rdbuf();
    const std::vector<Override> ov = {{"time.dt", "1e-9"},
                                      {"physics.artificial_viscosity.alpha", "0.0"},
                                      {"stabilisation.xsph", "0.0"},
                                      {"stabilisation.artificial_stress", "\"off\""}};
    Case c = parse_case(text.str(), "oscillating_plate.toml", ov, reg);
    c.initial.cantilever = false;
    Engine e(c, reg);
    e.begin_stage(0);
    ParticleStore& ps = e.particles();
    const FieldId fx = ps.find(field::pos), fv = ps.find(field::vel), fa = ps.find(field::acc),
                  fs = ps.find(field::stress), fm = ps.find(field::mass), fr = ps.find(field::rho);
    std::vector<std::size_t> dyn;
    for (std::size_t i = 0; i < ps.size(); ++i)
        if (ps.kind[i] == Kind::soil) dyn.push_back(i);
    const int n = static_cast<int>(dyn.size()), N = 2 * n;
    std::vector<std::vector<double>> keep;  // positions, velocity, stress and density at rest
    const FieldId saved[] = {fx, fv, fs, fr};
    for (FieldId id : saved)
        for (int k = 0; k < ps.components(id); ++k)
            keep.emplace_back(ps.data(id, k), ps.data(id, k) + ps.size());
    auto restore = [&] {
        std::size_t q = 0;
        for (FieldId id : saved)
            for (int k = 0; k < ps.components(id); ++k, ++q)
                std::copy(keep[q].begin(), keep[q].end(), ps.data(id, k));
    };
    const double dt = 1e-9;
    Eigen::MatrixXd K(N, N);
    for (int col = 0; col < N; ++col) {
        restore();
        ps.data(fv, col % 2)[dyn[col / 2]] = 1.0;
        e.step(1e9);
        std::vector<std::vector<double>> s(kStressComponents);
        for (int k = 0; k < kStressComponents; ++k)
            s[k].assign(ps.data(fs, k), ps.data(fs, k) + ps.size());
        restore();
        for (int k = 0; k < kStressComponents; ++k)
            std::copy(s[k].begin(), s[k].end(), ps.data(fs, k));
        e.step(1e9);
        for (int r = 0; r < n; ++r)
            for (int d = 0; d < 2; ++d)
                K(2 * r + d, col) = -ps.data(fm)[dyn[r]] * ps.data(fa, d)[dyn[r]] / dt;
    }
    Spectrum out;
    out.asymmetry = (K - K.transpose()).norm() / K.norm();
    Eigen::VectorXd isq(N);
    for (int r = 0; r < n; ++r) isq(2 * r) = isq(2 * r + 1) = 1.0 / std::sqrt(ps.data(fm)[dyn[r]]);
    const Eigen::MatrixXd A = isq.asDiagonal() * (0.5 * (K + K.transpose())) * isq.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
    for (int k = 0; k < N; ++k) out.negative += es.eigenvalues()(k) < 0;
    // the clamped-free mode shape (Gray et al. 2001, eq. 36) in mass-weighted coordinates
    const double kL = 1.875104068711961, kk = kL / 0.2;
    const double Mc = std::sin(kL) + std::sinh(kL), Nc = std::cos(kL) + std::cosh(kL);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(N);
    for (int r = 0; r < n; ++r) {
        const double z = kk * ps.data(fx, 0)[dyn[r]];
        b(2 * r + 1) = (Mc * (std::cos(z) - std::cosh(z)) - Nc * (std::sin(z) - std::sinh(z))) /
                       isq(2 * r + 1);
    }
    const Eigen::VectorXd proj = es.eigenvectors().transpose() * b;
    int best = 0;
    for (int k = 1; k < N; ++k)
        if (std::abs(proj(k)) > std::abs(proj(best))) best = k;
    out.share = proj(best) * proj(best) / b.squaredNorm();
    const double w2 = es.eigenvalues()(best);
    out.period = w2 > 0 ? 2 * M_PI / std::sqrt(w2) : NAN;
    return out;
}
}  // namespace

// Measured 0.2641 s: +3.9 % on Euler-Bernoulli (+3.0 % on Timoshenko), about half of the
// time-domain run's +8.3 % with Gray's artificial stress. That part is the operator error of the
// surface rows, whose first-order corrected gradient is taken 0.3 dx inside them
// (tests/verification/test_elastic_wave.cpp). Of the rest (+4.4 %), about 3 points were Gray's
// form softening smooth tension by eps kappa, which the consistent form (shipped for the plate)
// removes; the remaining 2-3 points come with the tensile instability that the artificial stress
// holds back. This linearisation about the unstressed plate contains neither.
// Tried and dropped (issue 3 follow-up): a second-order correction (a 5 x 5 Taylor fit with grad W
// and W (x_j - x_i)^2 test functions, exact for quadratic fields, with its adjoint in the
// momentum equation) brings this period to 0.2567 s (+1.0 %, +0.1 % on Timoshenko) when the wall
// particles keep the first-order fit, but its surface-row weights are about 120 times those of
// C^-1 (h = 1.3 dx): grid-scale noise there is amplified as much, the time-domain plate then runs
// 50 % long and a jittered block at h = 1.2 dx blows up in two steps.
// K is symmetric to 3 %: what is not is the clamp, whose wall particles carry stress extrapolated
// from the plate instead of a strain of their own. Its four negative modes of the symmetric part
// sit at the clamp's corners; the full matrix has no eigenvalue with a negative real part, but
// complex pairs (|Im omega^2| up to 5e5 s^-2). Zero wall stress (the variationally consistent
// clamp) makes K symmetric but the clamp soft: 0.463 s.
TEST_CASE(
    "oscillating plate operator: first bending period of the discrete stiffness within 5 % (H/dx = "
    "10)") {
    const double T_eb = 0.2541;  // VERIFICATION.md A.5, E' = E / (1 - nu^2), kL = 1.8751
    const Spectrum s = plate_spectrum();
    const double err = s.period / T_eb - 1;
    MESSAGE("period " << s.period << " s (" << 100 * err
                      << " % on Euler-Bernoulli), share of the mode shape " << s.share
                      << ", asymmetry " << s.asymmetry << ", negative modes " << s.negative);
    CHECK(s.share > 0.95);
    CHECK(s.asymmetry < 0.05);
    CHECK(std::abs(err) < 0.05);  // the tolerance at H/dx = 10
}
