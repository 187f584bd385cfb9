// The SPH terms of a step, each written once as a small pure function (inline: they are called
// per pair in the engine's loops, core/src/engine.cpp, which compose them; to change a term,
// change it here and its test in tests/unit/test_sph_terms.cpp). "The paper" is the seismic
// slope paper the code follows (its eqs. 4, 5 and 11); the other sources are named per term.
//
// Conventions: x_ij = x_i - x_j, grad_i W_ij = x_ij F(r_ij) with F = (dW/dr) / r (KernelT::F),
// V_j = m_j / rho_j, tensors row-major [p][q]. The functions take plain arrays of kDim (or of 2
// where a term is written for plane strain only, which its comment says) and keep the operation
// order of the loops they came from, so that results are bit for bit those of before.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "seisph/types.hpp"

namespace seisph::sph {

// ---------------------------------------------------------------- continuity (paper eq. 4)

/// One pair's share of the divergence in paper eq. 4: V_j (v_i - v_j) . grad_i W_ij, with
/// dv = v_i - v_j (already scaled by any pair modifier, e.g. eq. 11) and gw = grad_i W_ij.
inline double continuity_pair(double Vj, const double (&dv)[kDim], const double (&gw)[kDim]) {
    double vg = 0;
    for (int d = 0; d < kDim; ++d) vg += dv[d] * gw[d];
    return Vj * vg;
}

/// Paper eq. 4: d rho_i / dt = rho_i sum_j V_j (v_i - v_j) . grad_i W_ij, given the sum.
inline double continuity_rate(double rho_i, double divergence_sum) {
    return rho_i * divergence_sum;
}

/// One pair's share of the velocity gradient, L_i^pq = -sum_j V_j (v_i - v_j)^p grad_i^q W_ij
/// (the SPH gradient of the paper's eq. 3 applied to v, in the difference form that is exact
/// for a constant field); the strain rate and spin of the constitutive update come from it.
inline void velocity_gradient_pair(double (&L)[kDim][kDim], double Vj, const double (&dv)[kDim],
                                   const double (&gw)[kDim]) {
    for (int p = 0; p < kDim; ++p)
        for (int q = 0; q < kDim; ++q) L[p][q] -= Vj * dv[p] * gw[q];
}

// ---------------------------------------------------------------- momentum (paper eq. 5)

/// The pair tensor of paper eq. 5 without the viscosity: sigma_i / rho_i^2 + sigma_j / rho_j^2,
/// given si_over_rho2 = sigma_i / rho_i^2, sigma_j and 1 / rho_j^2.
inline void stress_pair_tensor(double (&T)[kDim][kDim], const double (&si_over_rho2)[kDim][kDim],
                               const double (&sj)[kDim][kDim], double inv_rhoj2) {
    for (int p = 0; p < kDim; ++p)
        for (int q = 0; q < kDim; ++q) T[p][q] = si_over_rho2[p][q] + sj[p][q] * inv_rhoj2;
}

/// Paper eq. 5, one pair: a_i^p += m_j (t_p - Pi_ij grad_i^p W_ij + T^pq grad_i^q W_ij), with T
/// the pair tensor (stress_pair_tensor plus any artificial stress) and t an acceleration per
/// unit m_j already contracted with its own gradients (the corrected stress terms of
/// corrected_stress_pair; zero otherwise). Gravity (F_i / rho_i) is added once per particle.
inline void momentum_pair(double (&ai)[kDim], double mj, const double (&T)[kDim][kDim],
                          double pi_ij, const double (&t)[kDim], const double (&gw)[kDim]) {
    for (int p = 0; p < kDim; ++p) {
        double a = t[p] - pi_ij * gw[p];
        for (int q = 0; q < kDim; ++q) a += T[p][q] * gw[q];
        ai[p] += mj * a;
    }
}

// ---------------------------------------------------------------- artificial viscosity

/// Monaghan's artificial viscosity (Monaghan 1992, eq. 4.2; the paper's Pi_ij of eq. 5):
///   Pi_ij = (-alpha c mu_ij + beta mu_ij^2) / rho_ij,  mu_ij = h v_ij . x_ij / (r_ij^2 + eta^2),
/// rho_ij = (rho_i + rho_j) / 2, for approaching pairs (v_ij . x_ij < 0) only, else 0.
struct MonaghanViscosity {
    double alpha = 0, beta = 0;
    double c = 0;     ///< sound speed (the largest P-wave speed of the case)
    double h = 0;     ///< smoothing length
    double eta2 = 0;  ///< eta^2 = 0.01 h^2: keeps mu finite for coincident particles
    double operator()(double vr, double r2, double rho_i, double rho_j) const {
        if (!(vr < 0)) return 0.0;
        const double mu = h * vr / (r2 + eta2);
        return (-alpha * c * mu + beta * mu * mu) / (0.5 * (rho_i + rho_j));
    }
};

// ---------------------------------------------------------------- artificial stress

/// Artificial stress of one particle (Gray, Monaghan & Swift 2001, eqs. 23-25; Monaghan 2000):
/// in the principal frame of the in-plane stress, R' = -eps sigma' / rho^2 for each tensile
/// principal stress, 0 for a compressive one, rotated back; R = (R_xx, R_yy, R_xy). Plane strain.
/// Without trigonometry (issue 22): the principal stresses are p1,2 = m +- r with m the mean
/// and r = sqrt(((sxx - syy) / 2)^2 + sxy^2); with both tensile R = -eps sigma / rho^2, with
/// only p1 tensile R = -eps p1 / rho^2 n1 n1^T, where n1 n1^T = (sigma - p2 I) / (p1 - p2)
/// (the spectral projector; p1 > 0 >= p2 makes r > 0). The same R as rotating into the frame
/// of theta = atan2(2 sxy, sxx - syy) / 2 and back, to round-off (tests/unit/test_sph_terms.cpp).
inline void gray_artificial_stress(double sxx, double syy, double sxy, double rho, double eps,
                                   double (&R)[3]) {
    const double m = 0.5 * (sxx + syy), d = 0.5 * (sxx - syy);
    const double r = std::sqrt(d * d + sxy * sxy);
    const double p1 = m + r, p2 = m - r;
    const double k = -eps / (rho * rho);
    if (!(p1 > 0)) {
        R[0] = R[1] = R[2] = 0.0;
    } else if (p2 > 0) {
        R[0] = k * sxx, R[1] = k * syy, R[2] = k * sxy;
    } else {
        const double f = k * p1 / (2.0 * r);
        R[0] = f * (sxx - p2), R[1] = f * (syy - p2), R[2] = f * sxy;
    }
}

/// The pair factor of the artificial stress, both forms the code has:
///   "gray":       f^n, f = W(r_ij) / W(dx) (Gray, Monaghan & Swift 2001, eq. 26);
///   "consistent": f^n - kappa, kappa its first moment over the lattice
///                 (artificial_stress_kappa in kernel.hpp), so that a linear R field exerts
///                 no net force in the bulk.
/// w_ratio = W(r_ij) / W(dx); kappa = 0 for Gray's form.
inline double artificial_stress_pair_factor(double w_ratio, double n, double kappa = 0.0) {
    return (w_ratio > 0 ? std::exp(n * std::log(w_ratio)) : 0.0) - kappa;
}

/// The tabulated pair factor at q = r / dr (linear interpolation in a table of
/// artificial_stress_pair_factor at r = k dr, k = 0 .. support / dr + 1).
inline double interpolate_table(const double* table, double q) {
    const auto k = static_cast<std::size_t>(q);
    return table[k] + (q - static_cast<double>(k)) * (table[k + 1] - table[k]);
}

/// Gray's pair term added to the eq. 5 pair tensor: T += f^n (R_i + R_j). Plane strain
/// (R = xx, yy, xy).
inline void add_artificial_stress(double (&T)[2][2], double fn, const double (&Ri)[3],
                                  const double (&Rj)[3]) {
    T[0][0] += fn * (Ri[0] + Rj[0]);
    T[1][1] += fn * (Ri[1] + Rj[1]);
    T[0][1] += fn * (Ri[2] + Rj[2]);
    T[1][0] += fn * (Ri[2] + Rj[2]);
}

/// The same in 3D, R = (R_xx, R_yy, R_zz, R_xy, R_xz, R_yz) (the stress's Voigt order).
inline void add_artificial_stress(double (&T)[3][3], double fn, const double (&Ri)[6],
                                  const double (&Rj)[6]) {
    constexpr int v[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) T[p][q] += fn * (Ri[v[p][q]] + Rj[v[p][q]]);
}

// ---------------------------------------------------------------- kernel-gradient correction

/// The correction matrix's pair term (Randles & Libersky 1996; Bonet & Lok 1999):
/// C_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij, i.e. C -= V_j x_ij (x) grad_i W_ij.
inline void correction_matrix_pair(double (&C)[kDim][kDim], double Vj, const double (&xij)[kDim],
                                   const double (&gw)[kDim]) {
    for (int p = 0; p < kDim; ++p)
        for (int q = 0; q < kDim; ++q) C[p][q] -= Vj * xij[p] * gw[q];
}

/// The same sum with F_ij factored out, as the symmetric form (C = C^T on the lattice's pairs):
/// w = -V_j F_ij, C += w x_ij (x) x_ij (upper triangle; C[1][0] set by the caller). Plane strain.
inline void correction_matrix_pair_sym(double (&C)[2][2], double w, double d0, double d1) {
    C[0][0] += w * d0 * d0, C[0][1] += w * d0 * d1, C[1][1] += w * d1 * d1;
}

/// C^-1 of a 2 x 2 correction matrix into inv; false (inv untouched) when |det C| <= 1e-3, the
/// threshold below which C counts as singular (an isolated particle keeps the plain gradient).
inline bool invert_correction(const double (&C)[2][2], double (&inv)[2][2]) {
    const double det = C[0][0] * C[1][1] - C[0][1] * C[1][0];
    if (!(std::abs(det) > 1e-3)) return false;
    inv[0][0] = C[1][1] / det, inv[0][1] = -C[0][1] / det;
    inv[1][0] = -C[1][0] / det, inv[1][1] = C[0][0] / det;
    return true;
}

/// C^-1 of a 3 x 3 correction matrix (cofactors), with the 2 x 2 version's threshold: false
/// (inv untouched) when |det C| <= 1e-3 (C ~ I in the bulk, so det C ~ 1).
inline bool invert_correction(const double (&C)[3][3], double (&inv)[3][3]) {
    const double c00 = C[1][1] * C[2][2] - C[1][2] * C[2][1];
    const double c01 = C[1][2] * C[2][0] - C[1][0] * C[2][2];
    const double c02 = C[1][0] * C[2][1] - C[1][1] * C[2][0];
    const double det = C[0][0] * c00 + C[0][1] * c01 + C[0][2] * c02;
    if (!(std::abs(det) > 1e-3)) return false;
    const double id = 1.0 / det;
    inv[0][0] = c00 * id;
    inv[0][1] = (C[0][2] * C[2][1] - C[0][1] * C[2][2]) * id;
    inv[0][2] = (C[0][1] * C[1][2] - C[0][2] * C[1][1]) * id;
    inv[1][0] = c01 * id;
    inv[1][1] = (C[0][0] * C[2][2] - C[0][2] * C[2][0]) * id;
    inv[1][2] = (C[0][2] * C[1][0] - C[0][0] * C[1][2]) * id;
    inv[2][0] = c02 * id;
    inv[2][1] = (C[0][1] * C[2][0] - C[0][0] * C[2][1]) * id;
    inv[2][2] = (C[0][0] * C[1][1] - C[0][1] * C[1][0]) * id;
    return true;
}

/// The corrected velocity gradient L = L~ C^-1: exact for a linear velocity field, also where
/// the support is cut by a free surface or a wall. Plane strain.
inline void correct_gradient(double (&L)[2][2], const double (&inv)[2][2]) {
    double Lc[2][2];
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) Lc[p][q] = L[p][0] * inv[0][q] + L[p][1] * inv[1][q];
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q) L[p][q] = Lc[p][q];
}

/// L = L~ C^-1 in 3D.
inline void correct_gradient(double (&L)[3][3], const double (&inv)[3][3]) {
    double Lc[3][3];
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
            Lc[p][q] = L[p][0] * inv[0][q] + L[p][1] * inv[1][q] + L[p][2] * inv[2][q];
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) L[p][q] = Lc[p][q];
}

/// The corrected kernel gradient g = C^-T grad W, with B = C^-1 row-major (B0 B1 / B2 B3): the
/// gradient for which sum_j V_j (phi_j - phi_i) g_ij is the corrected gradient of phi. Plane
/// strain.
inline void corrected_kernel_gradient(double (&g)[2], double B0, double B1, double B2, double B3,
                                      const double (&gw)[2]) {
    g[0] = B0 * gw[0] + B2 * gw[1];
    g[1] = B1 * gw[0] + B3 * gw[1];
}

/// g = C^-T grad W in 3D, B = C^-1 row-major (9 entries).
inline void corrected_kernel_gradient(double (&g)[3], const double (&B)[9], const double (&gw)[3]) {
    for (int q = 0; q < 3; ++q) g[q] = B[q] * gw[0] + B[3 + q] * gw[1] + B[6 + q] * gw[2];
}

/// The stress terms of eq. 5 with corrected gradients (Bonet & Lok 1999), one pair:
/// t^p += (sigma_i / rho_i^2)^pq g_i^q + sigma_j^pq / rho_j^2 g_j^q, still antisymmetric per pair
/// (linear momentum is conserved). sj is sigma_j (or the second-order S_j), not yet over rho_j^2.
inline void corrected_stress_pair(double (&t)[kDim], const double (&si_over_rho2)[kDim][kDim],
                                  const double (&gi)[kDim], const double (&sj)[kDim][kDim],
                                  double inv_rhoj2, const double (&gj)[kDim]) {
    for (int p = 0; p < kDim; ++p)
        for (int q = 0; q < kDim; ++q)
            t[p] += si_over_rho2[p][q] * gi[q] + sj[p][q] * inv_rhoj2 * gj[q];
}

// ---------------------------------------------------------------- XSPH

/// XSPH's pair weight (Monaghan 1989): w = W_ij 2 m_j / (rho_i + rho_j); the correction is
/// eps sum_j w (v_j - v_i), i.e. xc -= w (v_i - v_j) per pair, times eps at the end.
inline double xsph_weight(double Wij, double mj, double rho_i, double rho_j) {
    return Wij * 2.0 * mj / (rho_i + rho_j);
}

// ---------------------------------------------------------------- boundary pair modifier

/// Paper eq. 11 (after Hiraoka et al.) for a pair (soil i, boundary particle j of a boundary
/// that declares it): the pair sees V_B = (1 - beta) V_A + beta V_wall, i.e. the velocity
/// difference v_i - v_j scaled by
///   beta = min(beta_max, 1 + d_B / d_A),  d_A = (x_i - x_j) . n_j - d_B,
/// d_A the soil particle's distance to the boundary surface, d_B the boundary particle's depth
/// below it, n_j its normal into the soil; beta = beta_max where d_A <= 0, and 1 (the plain
/// pair) where beta_max <= 0 (a particle of another boundary).
inline double eq11_velocity_factor(double beta_max, double d_B, const double (&xij)[kDim],
                                   const double (&n)[kDim]) {
    if (beta_max <= 0) return 1.0;
    double dA = -d_B;
    for (int d = 0; d < kDim; ++d) dA += xij[d] * n[d];
    return dA > 0 ? std::min(beta_max, 1.0 + d_B / dA) : beta_max;
}

// ---------------------------------------------------------------- MLS / Shepard

/// First-order MLS correction of the kernel (Dilts 1999): with A = sum_j V_j W_ij p_j p_j^T,
/// p = (1, x_ij, y_ij) (j including i), beta = A^-1 e1 by Cramer's rule, and the corrected
/// weight of j is V_j W_ij (beta_0 + beta_1 x_ij + beta_2 y_ij): it reproduces a linear field
/// exactly. Returns false, with beta = (1 / A_00, 0, 0) (Shepard's zeroth order), when A is
/// singular (|det A| <= 1e-12 A_00^3 or A_00 <= 0). Plane strain.
inline bool mls_linear_correction(const double (&A)[3][3], double (&beta)[3]) {
    const double c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1];
    const double c01 = A[1][2] * A[2][0] - A[1][0] * A[2][2];
    const double c02 = A[1][0] * A[2][1] - A[1][1] * A[2][0];
    const double det = A[0][0] * c00 + A[0][1] * c01 + A[0][2] * c02;
    if (std::abs(det) > 1e-12 * std::pow(A[0][0], 3) && A[0][0] > 0) {
        beta[0] = c00 / det, beta[1] = c01 / det, beta[2] = c02 / det;
        return true;
    }
    beta[0] = 1.0 / A[0][0], beta[1] = 0.0, beta[2] = 0.0;
    return false;
}

/// One neighbour's term of the MLS moment matrix: A += w p p^T, p = (1, x_ij, y_ij).
inline void mls_moment_pair(double (&A)[3][3], double w, double dx, double dy) {
    const double p[3] = {1.0, dx, dy};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) A[a][b] += w * p[a] * p[b];
}

/// The MLS-corrected weight of a neighbour at (x_ij, y_ij) with plain weight w = V_j W_ij.
inline double mls_weight(const double (&beta)[3], double w, double dx, double dy) {
    return w * (beta[0] + beta[1] * dx + beta[2] * dy);
}

/// The 3D first-order MLS correction: p = (1, x_ij, y_ij, z_ij), A 4 x 4 (symmetric, positive
/// semi-definite), beta = A^-1 e1 by Gauss-Jordan elimination without pivoting (stable for such
/// A). Singular (a pivot <= 1e-10 of its diagonal entry, as for neighbours all in one plane, or
/// A_00 <= 0): false, with Shepard's beta = (1 / A_00, 0, 0, 0).
inline bool mls_linear_correction(const double (&A)[4][4], double (&beta)[4]) {
    double M[4][5];
    for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) M[a][b] = A[a][b];
        M[a][4] = a == 0 ? 1.0 : 0.0;
    }
    bool ok = true;
    for (int c = 0; c < 4 && ok; ++c) {
        if (!(A[c][c] > 0) || !(M[c][c] > 1e-10 * A[c][c])) {
            ok = false;
            break;
        }
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            const double f = M[r][c] / M[c][c];
            for (int b = c; b < 5; ++b) M[r][b] -= f * M[c][b];
        }
    }
    if (ok) {
        for (int a = 0; a < 4; ++a) beta[a] = M[a][4] / M[a][a];
        return true;
    }
    beta[0] = 1.0 / A[0][0], beta[1] = beta[2] = beta[3] = 0.0;
    return false;
}

/// A += w p p^T, p = (1, x_ij, y_ij, z_ij) (3D).
inline void mls_moment_pair(double (&A)[4][4], double w, const double (&d)[3]) {
    const double p[4] = {1.0, d[0], d[1], d[2]};
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) A[a][b] += w * p[a] * p[b];
}

/// The MLS-corrected weight in 3D.
inline double mls_weight(const double (&beta)[4], double w, const double (&d)[3]) {
    return w * (beta[0] + beta[1] * d[0] + beta[2] * d[1] + beta[3] * d[2]);
}

}  // namespace seisph::sph
