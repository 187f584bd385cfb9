// The oscillating plate's spatial operator alone: the discrete stiffness matrix of the clamped
// plate (H/dx = 10, no artificial stress, viscosity or XSPH) built column by column, and its
// first bending period from the eigenproblem K u = omega^2 M u, against the Euler-Bernoulli
// closed form of VERIFICATION.md A.5 (0.2541 s; Timoshenko with kappa = 5/6 and rotary inertia
// is 0.96 % longer, 0.2565 s). The degrees of freedom are the plate's particles; those the clamp
// holds (x < 0) are not.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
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
Spectrum plate_spectrum(std::vector<Override> ov) {
    Registry reg;
    test::use_build_plugins(reg);
    std::ifstream f("configs/verification/oscillating_plate.toml");
    REQUIRE(f.good());
    std::stringstream text;
    text << f.rdbuf();
    for (Override o :
         {Override{"time.dt", "1e-9"}, Override{"physics.artificial_viscosity.alpha", "0.0"},
          Override{"stabilisation.xsph", "0.0"},
          Override{"stabilisation.artificial_stress", "\"off\""}})
        ov.push_back(o);
    Case c = parse_case(text.str(), "oscillating_plate.toml", ov, reg);
    c.initial.cantilever = false;
    Engine e(c, reg);
    e.begin_stage(0);
    ParticleStore& ps = e.particles();
    const FieldId fx = ps.find(field::pos), fv = ps.find(field::vel), fa = ps.find(field::acc),
                  fs = ps.find(field::stress), fm = ps.find(field::mass), fr = ps.find(field::rho);
    std::vector<std::size_t> dyn;
    for (std::size_t i = 0; i < ps.size(); ++i)
        // soil in a boundary's group (past the bodies' groups) is the clamp's
        if (ps.kind[i] == Kind::soil && ps.group[i] < c.bodies.size()) dyn.push_back(i);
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
    MESSAGE("stiffness of " << N << " degrees of freedom, asymmetry " << out.asymmetry);
    Eigen::VectorXd isq(N);
    for (int r = 0; r < n; ++r) isq(2 * r) = isq(2 * r + 1) = 1.0 / std::sqrt(ps.data(fm)[dyn[r]]);
    // the clamped-free mode shape (Gray et al. 2001, eq. 36) in mass-weighted coordinates
    const double kL = 1.875104068711961, kk = kL / 0.2;
    const double Mc = std::sin(kL) + std::sinh(kL), Nc = std::cos(kL) + std::cosh(kL);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(N);
    for (int r = 0; r < n; ++r) {
        const double z = kk * ps.data(fx, 0)[dyn[r]];
        b(2 * r + 1) = (Mc * (std::cos(z) - std::cosh(z)) - Nc * (std::sin(z) - std::sinh(z))) /
                       isq(2 * r + 1);
    }
    const Eigen::MatrixXd A = isq.asDiagonal() * K * isq.asDiagonal();
    double w2 = NAN;
    if (out.asymmetry < 1e-6) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (A + A.transpose()));
        for (int k = 0; k < N; ++k) out.negative += es.eigenvalues()(k) < 0;
        const Eigen::VectorXd proj = es.eigenvectors().transpose() * b;
        int best = 0;
        for (int k = 1; k < N; ++k)
            if (std::abs(proj(k)) > std::abs(proj(best))) best = k;
        out.share = proj(best) * proj(best) / b.squaredNorm();
        w2 = es.eigenvalues()(best);
    } else {
        // Not symmetric: the eigenvalues of the symmetric part are not those of K (with the
        // rigid_wall clamp the symmetric part put the mode at 0.2641 s, K itself at 0.2726 s).
        const Eigen::EigenSolver<Eigen::MatrixXd> es(A);
        const Eigen::MatrixXcd vecs = es.eigenvectors();  // computed on each call: once here
        int best = 0;
        double best_share = -1;
        for (int k = 0; k < N; ++k) {
            const Eigen::VectorXcd vk = vecs.col(k);
            const double p = std::norm(vk.dot(b.cast<std::complex<double>>())) /
                             (vk.squaredNorm() * b.squaredNorm());
            if (p > best_share) best_share = p, best = k;
            out.negative += es.eigenvalues()(k).real() < 0;
        }
        out.share = best_share;
        w2 = es.eigenvalues()(best).real();
    }
    out.period = w2 > 0 ? 2 * M_PI / std::sqrt(w2) : NAN;
    return out;
}
}  // namespace

// The shipped plate: the clamp holds the plate's own particles (x < 0), whose stress comes from
// their own strain, and the second-order correction. K must be symmetric (the momentum term is the
// adjoint of the velocity gradient, the second-order part included; the clamp adds no stress of its
// own), with no negative mode, and its first bending mode within the 5 % at H/dx = 10.
// Measured: 0.2626 s (+3.36 %; Timoshenko +2.4 %), asymmetry 8e-9. The same at h = 1.2 / 1.5 dx:
// +3.07 / +3.87 %; at H/dx = 20: 0.2583 s (+1.65 %; Timoshenko +0.70 %).
// Without the second-order correction: 0.2711 s (+6.68 %; h = 1.2 / 1.5 dx: +5.72 / +8.49 %), the
// first-order corrected gradient of a surface row being that of a point 0.3 dx inside it
// (test_elastic_wave.cpp). The time-domain plate lands where this operator does: 0.2634 s (+3.70 %)
// with the correction, over 0.6 s with the artificial stress on; without it, at V_f = 1e-4 and
// no artificial stress (linear, no tensile instability), 0.2711 s, the operator's +6.7 %.
// History (issue 3): the plate used to be clamped by rigid_wall layers whose stress is extrapolated
// from the plate. That K is 3 % asymmetric; this test then analysed its symmetric part (0.2641 s,
// +3.9 %) and the 2-3 points more of the time-domain run were put down to the tensile instability.
// K itself has its mode at 0.2726 s (+7.27 %), and a linear run at V_f = 1e-4 without artificial
// stress gives 0.2725 s: it was the operator all along.
TEST_CASE(
    "oscillating plate operator: symmetric stiffness, first bending period within 5 % (H/dx = 10), "
    "the second-order correction shortens it") {
    const double T_eb = 0.2541;  // VERIFICATION.md A.5, E' = E / (1 - nu^2), kL = 1.8751
    const Spectrum s = plate_spectrum({});
    const Spectrum f = plate_spectrum({{"discretisation.second_order_correction", "false"}});
    const double err = s.period / T_eb - 1, err_f = f.period / T_eb - 1;
    MESSAGE("period " << s.period << " s (" << 100 * err
                      << " % on Euler-Bernoulli), share of the mode shape " << s.share
                      << ", asymmetry " << s.asymmetry << ", negative modes " << s.negative);
    MESSAGE("first-order correction only: " << f.period << " s (" << 100 * err_f
                                            << " %), asymmetry " << f.asymmetry);
    CHECK(s.share > 0.95);
    CHECK(s.asymmetry < 1e-6);
    CHECK(f.asymmetry < 1e-6);
    CHECK(s.negative == 0);
    CHECK(std::abs(err) < 0.05);  // the tolerance at H/dx = 10
    CHECK(err_f > err);
}
