// The SPH terms of seisph/sph_terms.hpp, each alone, against closed forms: on a square lattice
// around a particle (full, or cut by a free surface), with linear fields whose exact gradient,
// divergence and stress divergence are known.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "seisph/initial_conditions.hpp"
#include "seisph/kernel.hpp"
#include "seisph/sph_terms.hpp"
#include "seisph/tensor.hpp"

using namespace seisph;

namespace {

// Neighbours j of a particle i at the origin on a square lattice of spacing dx, within the
// support of K; with `cut`, only those with y <= 0 (i on a free surface facing +y).
struct Pair {
    double xij[2];  // x_i - x_j
    double gw[2];   // grad_i W_ij
    double W;
};
std::vector<Pair> lattice(const KernelT<CubicSpline>& K, double dx, bool cut = false) {
    std::vector<Pair> out;
    const int reach = static_cast<int>(std::ceil(K.support() / dx));
    for (int a = -reach; a <= reach; ++a)
        for (int b = -reach; b <= reach; ++b) {
            if (a == 0 && b == 0) continue;
            const double xj = a * dx, yj = b * dx, r = std::hypot(xj, yj);
            if (r >= K.support() || (cut && yj > 0)) continue;
            const double F = K.F(r);
            out.push_back({{-xj, -yj}, {-xj * F, -yj * F}, K.W(r)});
        }
    return out;
}

constexpr double dx = 0.1, rho = 2000.0, V = dx * dx, mass = rho * V;
const KernelT<CubicSpline> K(1.3 * dx);

}  // namespace

TEST_CASE("continuity (paper eq. 4): d rho/dt = -rho c tr(A) for v = A x on a full lattice") {
    // v_i - v_j = A x_ij, so sum_j V_j (A x_ij) . x_ij F = -tr(A C), C = -sum_j V_j x_ij x_ij^T F;
    // the full lattice's C is c I with c = 1 to the kernel's discretisation error.
    const double A[2][2] = {{0.3, -0.7}, {0.2, -0.5}};
    double div = 0, C[2][2] = {};
    for (const Pair& p : lattice(K, dx)) {
        const double dv[2] = {A[0][0] * p.xij[0] + A[0][1] * p.xij[1],
                              A[1][0] * p.xij[0] + A[1][1] * p.xij[1]};
        div += sph::continuity_pair(V, dv, p.gw);
        sph::correction_matrix_pair(C, V, p.xij, p.gw);
    }
    CHECK(C[0][0] == doctest::Approx(C[1][1]).epsilon(1e-12));
    CHECK(std::abs(C[0][1]) < 1e-12);
    CHECK(std::abs(C[0][0] - 1.0) < 0.02);  // partition of the gradient on the lattice
    const double c = C[0][0];
    CHECK(sph::continuity_rate(rho, div) == doctest::Approx(-rho * c * (A[0][0] + A[1][1])));
    // A pure shear (tr A = 0) does not compress
    const double S[2][2] = {{0.0, 1.0}, {1.0, 0.0}};
    double div_s = 0;
    for (const Pair& p : lattice(K, dx)) {
        const double dv[2] = {S[0][1] * p.xij[1], S[1][0] * p.xij[0]};
        div_s += sph::continuity_pair(V, dv, p.gw);
    }
    CHECK(std::abs(div_s) < 1e-10);
}

TEST_CASE(
    "kernel-gradient correction: the corrected gradient of a linear field is exact at a "
    "free surface") {
    const double A[2][2] = {{0.3, -0.7}, {0.2, -0.5}};
    double L[2][2] = {}, C[2][2] = {};
    for (const Pair& p : lattice(K, dx, true)) {
        const double dv[2] = {A[0][0] * p.xij[0] + A[0][1] * p.xij[1],
                              A[1][0] * p.xij[0] + A[1][1] * p.xij[1]};
        sph::velocity_gradient_pair(L, V, dv, p.gw);
        sph::correction_matrix_pair(C, V, p.xij, p.gw);
    }
    // uncorrected, the half support misses about half of the gradient across the surface
    CHECK(std::abs(L[0][1] - A[0][1]) > 0.1 * std::abs(A[0][1]));
    double inv[2][2] = {};
    REQUIRE(sph::invert_correction(C, inv));
    sph::correct_gradient(L, inv);
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) CHECK(L[p][q] == doctest::Approx(A[p][q]).epsilon(1e-12));

    // the corrected kernel gradient C^-T grad W: sum_j V_j (phi_j - phi_i) g_ij = grad phi
    const double grad[2] = {2.0, -3.0};
    double G[2] = {};
    for (const Pair& p : lattice(K, dx, true)) {
        double g[2];
        sph::corrected_kernel_gradient(g, inv[0][0], inv[0][1], inv[1][0], inv[1][1], p.gw);
        const double dphi = -(grad[0] * p.xij[0] + grad[1] * p.xij[1]);  // phi_j - phi_i
        G[0] += V * dphi * g[0], G[1] += V * dphi * g[1];
    }
    CHECK(G[0] == doctest::Approx(grad[0]).epsilon(1e-12));
    CHECK(G[1] == doctest::Approx(grad[1]).epsilon(1e-12));

    // the symmetric form with F factored out gives the same matrix
    double Cs[2][2] = {};
    for (const Pair& p : lattice(K, dx, true)) {
        const double F = K.F(std::hypot(p.xij[0], p.xij[1]));
        sph::correction_matrix_pair_sym(Cs, -V * F, p.xij[0], p.xij[1]);
    }
    CHECK(Cs[0][0] == doctest::Approx(C[0][0]).epsilon(1e-12));
    CHECK(Cs[0][1] == doctest::Approx(C[0][1]).epsilon(1e-12));
    CHECK(Cs[1][1] == doctest::Approx(C[1][1]).epsilon(1e-12));

    // an isolated particle: C = 0 is singular, inv stays untouched
    const double Z[2][2] = {};
    double keep[2][2] = {{7, 7}, {7, 7}};
    CHECK_FALSE(sph::invert_correction(Z, keep));
    CHECK(keep[0][0] == 7);
}

TEST_CASE(
    "momentum (paper eq. 5): a uniform stress exerts no force, a linear one its "
    "divergence") {
    // sigma_xx = s0 + k x, sigma_xy = s1 + q y (others constant): on the full lattice
    // a_x = c (k + q) / rho, a_y = 0 (with i at the origin, sum_j m_j (sigma_i + sigma_j)/rho^2
    // x_ij F = -rho^-1 sum_j V_j sigma_j x_j F x_j).
    const double s0 = -5e4, k = 2e5, s1 = 3e3, q = -4e4, syy = -2e4;
    double ai[2] = {}, a0[2] = {}, C[2][2] = {};
    const double zero[2] = {};
    const double si[2][2] = {{s0 / (rho * rho), s1 / (rho * rho)},
                             {s1 / (rho * rho), syy / (rho * rho)}};
    for (const Pair& p : lattice(K, dx)) {
        const double xj = -p.xij[0], yj = -p.xij[1];
        const double sj[2][2] = {{s0 + k * xj, s1 + q * yj}, {s1 + q * yj, syy}};
        const double su[2][2] = {{s0, s1}, {s1, syy}};
        double T[2][2], Tu[2][2];
        sph::stress_pair_tensor(T, si, sj, 1.0 / (rho * rho));
        sph::stress_pair_tensor(Tu, si, su, 1.0 / (rho * rho));
        sph::momentum_pair(ai, mass, T, 0.0, zero, p.gw);
        sph::momentum_pair(a0, mass, Tu, 0.0, zero, p.gw);
        sph::correction_matrix_pair(C, V, p.xij, p.gw);
    }
    CHECK(std::abs(a0[0]) < 1e-9);
    CHECK(std::abs(a0[1]) < 1e-9);
    CHECK(ai[0] == doctest::Approx(C[0][0] * (k + q) / rho).epsilon(1e-10));
    CHECK(std::abs(ai[1]) < 1e-9);
    // the viscosity term: a_i^p -= m_j Pi_ij grad_i^p W_ij for one pair
    double av[2] = {};
    const double T0[2][2] = {}, gw[2] = {0.5, -2.0};
    sph::momentum_pair(av, 3.0, T0, 0.25, zero, gw);
    CHECK(av[0] == doctest::Approx(-3.0 * 0.25 * 0.5));
    CHECK(av[1] == doctest::Approx(3.0 * 0.25 * 2.0));
}

TEST_CASE("corrected momentum: linear stress at a free surface gives its exact divergence") {
    // Bonet & Lok: a_i = sum_j m_j (sigma_i/rho^2 g_i + sigma_j/rho^2 g_j), g = C^-T grad W. With
    // one C^-1 for i and j (a uniform lattice) and sigma_xx = s0 + k x only:
    //   a_x = rho^-1 sum_j V_j (sigma_j - sigma_i) g_x + 2 s0 / rho sum_j V_j g_x
    //       = k / rho + 2 s0 / rho sum_j V_j g_x   (the corrected gradient is exact), a_y = 0.
    const double s0 = -5e4, k = 2e5;
    double C[2][2] = {};
    const auto pairs = lattice(K, dx, true);
    for (const Pair& p : pairs) sph::correction_matrix_pair(C, V, p.xij, p.gw);
    double inv[2][2] = {};
    REQUIRE(sph::invert_correction(C, inv));
    double t[2] = {}, a[2] = {}, ap[2] = {};
    const double zero[2] = {};
    const double si[2][2] = {{s0 / (rho * rho), 0}, {0, 0}};
    for (const Pair& p : pairs) {
        const double sj[2][2] = {{s0 + k * -p.xij[0], 0}, {0, 0}};
        double g[2];
        sph::corrected_kernel_gradient(g, inv[0][0], inv[0][1], inv[1][0], inv[1][1], p.gw);
        sph::corrected_stress_pair(t, si, g, sj, 1.0 / (rho * rho), g);
        double T[2][2];
        sph::stress_pair_tensor(T, si, sj, 1.0 / (rho * rho));
        sph::momentum_pair(ap, mass, T, 0.0, zero, p.gw);
    }
    const double T0[2][2] = {}, g0[2] = {};
    sph::momentum_pair(a, mass, T0, 0.0, t, g0);
    double sg[2] = {};
    for (const Pair& p : pairs) {
        double g[2];
        sph::corrected_kernel_gradient(g, inv[0][0], inv[0][1], inv[1][0], inv[1][1], p.gw);
        sg[0] += V * g[0], sg[1] += V * g[1];
    }
    CHECK(a[0] == doctest::Approx(k / rho + 2 * s0 / rho * sg[0]).epsilon(1e-10));
    CHECK(std::abs(a[1]) < 1e-12 * k / rho);
    CHECK(std::abs(ap[0] - k / rho) > 0.1 * k / rho);  // the plain form at the surface is off
}

TEST_CASE("Monaghan artificial viscosity") {
    // mu = h v.x / (r^2 + eta^2) = 0.1 * -1 / (0.0099 + 0.0001) = -10;
    // Pi = (-alpha c mu + beta mu^2) / rho_ij = (1 * 50 * 10 + 0.5 * 100) / 1100 = 0.5
    const sph::MonaghanViscosity av{1.0, 0.5, 50.0, 0.1, 1e-4};
    CHECK(av(-1.0, 0.0099, 1000.0, 1200.0) == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(av(+1.0, 0.0099, 1000.0, 1200.0) == 0.0);  // receding pairs: none
    CHECK(av(0.0, 0.0099, 1000.0, 1200.0) == 0.0);
    // coincident particles: finite (eta)
    CHECK(std::isfinite(av(-1.0, 0.0, 1000.0, 1000.0)));
    // one place to change it: alpha only (beta = 0) is linear in the approach speed
    const sph::MonaghanViscosity lin{1.0, 0.0, 50.0, 0.1, 1e-4};
    CHECK(lin(-2.0, 0.0099, 1000.0, 1200.0) ==
          doctest::Approx(2 * lin(-1.0, 0.0099, 1000.0, 1200.0)));
}

TEST_CASE("artificial stress (Gray, Monaghan & Swift 2001): tensile principal stresses only") {
    const double eps = 0.3, r = 2.0;
    double R[3];
    sph::gray_artificial_stress(1000.0, -500.0, 0.0, r, eps, R);
    CHECK(R[0] == doctest::Approx(-eps * 1000.0 / (r * r)));
    CHECK(std::abs(R[1]) < 1e-12);
    CHECK(std::abs(R[2]) < 1e-12);
    sph::gray_artificial_stress(-1000.0, -500.0, 100.0, r, eps, R);  // all compressive
    CHECK(R[0] == 0.0);
    CHECK(R[1] == 0.0);
    CHECK(R[2] == 0.0);
    // the same uniaxial tension rotated by 30 degrees: R rotates with it
    const double th = std::numbers::pi / 6, c = std::cos(th), s = std::sin(th);
    const double p1 = 1000.0, p2 = -500.0;
    sph::gray_artificial_stress(c * c * p1 + s * s * p2, s * s * p1 + c * c * p2, c * s * (p1 - p2),
                                r, eps, R);
    const double r1 = -eps * p1 / (r * r);
    CHECK(R[0] == doctest::Approx(c * c * r1));
    CHECK(R[1] == doctest::Approx(s * s * r1));
    CHECK(R[2] == doctest::Approx(c * s * r1));

    // against the rotation it replaces (into the principal frame by atan2, and back), over
    // stress states of every sign pattern, including pure shear and an isotropic state
    auto by_rotation = [&](double sxx, double syy, double sxy, double (&out)[3]) {
        const double t = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
        const double cc = std::cos(t), ss = std::sin(t), c2 = cc * cc, s2 = ss * ss, cs = cc * ss;
        const double q1 = c2 * sxx + 2 * cs * sxy + s2 * syy, q2 = s2 * sxx - 2 * cs * sxy + c2 * syy;
        const double a1 = q1 > 0 ? -eps * q1 / (r * r) : 0.0, a2 = q2 > 0 ? -eps * q2 / (r * r) : 0.0;
        out[0] = c2 * a1 + s2 * a2, out[1] = s2 * a1 + c2 * a2, out[2] = cs * (a1 - a2);
    };
    const double states[][3] = {{1000, -500, 0},  {-500, 1000, 300}, {200, 300, 400},
                                {-200, -300, 400}, {0, 0, 250},      {800, 800, 0},
                                {-800, -800, 0},   {50, -4000, -20}, {1e-3, 2e-3, -5e-3},
                                {3000, 1000, -1200}};
    for (const auto& st : states) {
        CAPTURE(st[0]);
        CAPTURE(st[1]);
        CAPTURE(st[2]);
        double A[3], B[3];
        sph::gray_artificial_stress(st[0], st[1], st[2], r, eps, A);
        by_rotation(st[0], st[1], st[2], B);
        const double scale = eps * (std::abs(st[0]) + std::abs(st[1]) + std::abs(st[2])) / (r * r);
        for (int k = 0; k < 3; ++k) CHECK(std::abs(A[k] - B[k]) <= 1e-13 * scale);
    }

    // pair term: T += f^n (R_i + R_j)
    double T[2][2] = {};
    const double Ri[3] = {1, 2, 3}, Rj[3] = {10, 20, 30};
    sph::add_artificial_stress(T, 0.5, Ri, Rj);
    CHECK(T[0][0] == 5.5);
    CHECK(T[1][1] == 11.0);
    CHECK(T[0][1] == 16.5);
    CHECK(T[1][0] == 16.5);
}

TEST_CASE("artificial stress pair factor, both forms") {
    // Gray's f^n: 1 at r = dx, (1/2)^4 at W = W(dx)/2, 0 outside the support
    CHECK(sph::artificial_stress_pair_factor(1.0, 4.0) == doctest::Approx(1.0));
    CHECK(sph::artificial_stress_pair_factor(0.5, 4.0) == doctest::Approx(1.0 / 16));
    CHECK(sph::artificial_stress_pair_factor(0.0, 4.0) == 0.0);
    // consistent: f^n - kappa, whose first moment over the lattice vanishes
    const Kernel Kr(KernelType::cubic_spline, 1.3 * dx);
    const double n = 4.0, kappa = artificial_stress_kappa(Kr, dx, n);
    CHECK(kappa > 0.0);
    CHECK(kappa < 1.0);
    double moment = 0, scale = 0;
    for (const Pair& p : lattice(K, dx)) {
        const double r = std::hypot(p.xij[0], p.xij[1]);
        const double w = p.xij[0] * p.xij[0] * K.F(r);
        moment += w * sph::artificial_stress_pair_factor(K.W(r) / K.W(dx), n, kappa);
        scale += std::abs(w);
    }
    CHECK(std::abs(moment) < 1e-12 * scale);
    // the table the pair loop interpolates: exact at the nodes and linear between
    const double tab[3] = {1.0, 0.5, 0.0};
    CHECK(sph::interpolate_table(tab, 0.0) == 1.0);
    CHECK(sph::interpolate_table(tab, 1.5) == doctest::Approx(0.25));
}

TEST_CASE("eq. 11 virtual velocity factor") {
    // boundary particle at depth d_B = 0.05 below the surface y = 0, normal +y; soil particle at
    // height d_A above it: x_ij . n = d_A + d_B
    const double n[2] = {0.0, 1.0}, dB = 0.05;
    const double near[2] = {0.3, 0.2 + dB};  // d_A = 0.2: beta = 1 + 0.05/0.2 = 1.25
    CHECK(sph::eq11_velocity_factor(1.5, dB, near, n) == doctest::Approx(1.25));
    const double close[2] = {0.0, 0.01 + dB};  // d_A = 0.01: 1 + 5 = 6, capped at beta_max
    CHECK(sph::eq11_velocity_factor(1.5, dB, close, n) == 1.5);
    const double below[2] = {0.0, -0.01 + dB};  // d_A <= 0: beta_max
    CHECK(sph::eq11_velocity_factor(1.5, dB, below, n) == 1.5);
    CHECK(sph::eq11_velocity_factor(0.0, dB, near, n) == 1.0);  // not an eq. 11 particle
}

TEST_CASE("XSPH weight") {
    CHECK(sph::xsph_weight(3.0, 2.0, 1000.0, 3000.0) == doctest::Approx(3.0 * 2 * 2.0 / 4000.0));
}

TEST_CASE("MLS reproduces a linear field at a free surface, Shepard only a constant") {
    // phi = a + b x + c y over the half support; the filtered value at i must be phi_i = a.
    const double a = 4.0, b = 30.0, c = -20.0;
    auto phi = [&](const double(&xij)[2]) { return a - b * xij[0] - c * xij[1]; };
    const double w0 = K.W(0.0) * V;
    double A[3][3] = {};
    A[0][0] = w0;
    const auto pairs = lattice(K, dx, true);
    for (const Pair& p : pairs) sph::mls_moment_pair(A, p.W * V, p.xij[0], p.xij[1]);
    double beta[3];
    REQUIRE(sph::mls_linear_correction(A, beta));
    double sw = w0 * beta[0], acc = a * w0 * beta[0], sws = w0, accs = a * w0;
    for (const Pair& p : pairs) {
        const double w = sph::mls_weight(beta, p.W * V, p.xij[0], p.xij[1]);
        sw += w, acc += w * phi(p.xij);
        sws += p.W * V, accs += p.W * V * phi(p.xij);
    }
    CHECK(sw == doctest::Approx(1.0).epsilon(1e-12));  // MLS weights sum to one
    CHECK(acc / sw == doctest::Approx(a).epsilon(1e-12));
    CHECK(std::abs(accs / sws - a) > 0.05 * std::abs(c * dx));  // Shepard: biased by the cut
    // and both reproduce a constant
    double c0 = 0, cs = 0;
    for (const Pair& p : pairs) c0 += sph::mls_weight(beta, p.W * V, p.xij[0], p.xij[1]) * a;
    c0 += w0 * beta[0] * a;
    for (const Pair& p : pairs) cs += p.W * V * a;
    cs += w0 * a;
    CHECK(c0 == doctest::Approx(a).epsilon(1e-12));
    CHECK(cs / sws == doctest::Approx(a).epsilon(1e-12));
    // a lone particle: A singular in x, y -> Shepard's beta = (1 / A_00, 0, 0)
    double lone[3][3] = {{w0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    CHECK_FALSE(sph::mls_linear_correction(lone, beta));
    CHECK(beta[0] == doctest::Approx(1.0 / w0));
    CHECK(beta[1] == 0.0);
}

TEST_CASE("Jaumann rate: one function, W s - s W in 3D, in-plane only in plane strain") {
    const Sym3 s0{-100e3, -40e3, -45e3, 25e3, 8e3, -6e3};
    const double wxy = 0.3, wxz = -0.2, wyz = 0.1, dt = 1e-3;
    Sym3 s = s0;
    jaumann_rotate(s, wxy, wxz, wyz, dt);
    Eigen::Matrix3d S, W;
    S << s0.xx, s0.xy, s0.xz, s0.xy, s0.yy, s0.yz, s0.xz, s0.yz, s0.zz;
    W << 0, wxy, wxz, -wxy, 0, wyz, -wxz, -wyz, 0;
    const Eigen::Matrix3d want = S + dt * (W * S - S * W);
    const double tol = 1e-12 * S.norm();
    CHECK(std::abs(s.xx - want(0, 0)) < tol);
    CHECK(std::abs(s.yy - want(1, 1)) < tol);
    CHECK(std::abs(s.zz - want(2, 2)) < tol);
    CHECK(std::abs(s.xy - want(0, 1)) < tol);
    CHECK(std::abs(s.xz - want(0, 2)) < tol);
    CHECK(std::abs(s.yz - want(1, 2)) < tol);

    // plane strain: spin about z only, no out-of-plane shear: s_zz untouched, xz = yz = 0
    Sym3 p{-100e3, -40e3, -45e3, 25e3, 0, 0};
    jaumann_rotate(p, wxy, 0, 0, dt);
    CHECK(p.zz == -45e3);
    CHECK(p.xz == 0.0);
    CHECK(p.yz == 0.0);
    CHECK(p.xy == doctest::Approx(25e3 + dt * wxy * (-40e3 + 100e3)).epsilon(1e-14));
    // spin of a row-major L: W_xy = (L_xy - L_yx) / 2
    const double L2[4] = {0.1, 0.7, -0.3, 0.2};
    CHECK(spin_of<2>(L2).xy == doctest::Approx(0.5));
    CHECK(spin_of<2>(L2).xz == 0.0);
    const double L3[9] = {0, 1, 2, 3, 0, 5, 6, 7, 0};
    const Spin w3 = spin_of<3>(L3);
    CHECK(w3.xy == doctest::Approx(-1.0));
    CHECK(w3.xz == doctest::Approx(-2.0));
    CHECK(w3.yz == doctest::Approx(-1.0));
}

TEST_CASE("verification initial conditions: cantilever mode and Gaussian pulse") {
    InitialCase in;
    in.cantilever = true, in.cantilever_length = 0.2, in.cantilever_amplitude = 0.57;
    CHECK(cantilever_mode_velocity(in, 0.0) == 0.0);  // clamped
    CHECK(cantilever_mode_velocity(in, -0.01) == 0.0);
    CHECK(cantilever_mode_velocity(in, 0.2) == doctest::Approx(0.57).epsilon(1e-12));  // the tip
    // clamped: zero slope at the root, v ~ x^2 near it
    const double v1 = cantilever_mode_velocity(in, 1e-3), v2 = cantilever_mode_velocity(in, 2e-3);
    CHECK(v2 / v1 == doctest::Approx(4.0).epsilon(1e-2));
    in.pulse = true, in.pulse_centre = 1.0, in.pulse_width = 0.2, in.pulse_amplitude = 0.01;
    CHECK(velocity_pulse(in, 1.0) == doctest::Approx(0.01));
    CHECK(velocity_pulse(in, 1.2) == doctest::Approx(0.01 * std::exp(-0.5)));
    CHECK(velocity_pulse(in, 0.8) == doctest::Approx(0.01 * std::exp(-0.5)));
}
