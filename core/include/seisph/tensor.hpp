// Small tensor helpers shared by the engine and plugins (inline: used per particle).
#pragma once

#include <cmath>

#include "seisph/types.hpp"

namespace seisph {

/// Voigt index of component (a, b) in Sym3 order xx yy zz xy xz yz.
inline constexpr int kVoigt[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

inline double get(const Sym3& s, int a, int b) {
    const double* v = &s.xx;
    return v[kVoigt[a][b]];
}

inline double mean_stress(const Sym3& s) {
    return s.trace() / 3.0;
}

/// Deviatoric part.
inline Sym3 deviator(const Sym3& s) {
    const double p = mean_stress(s);
    return {s.xx - p, s.yy - p, s.zz - p, s.xy, s.xz, s.yz};
}

/// Second invariant of the deviator J2 = s:s / 2.
inline double j2(const Sym3& s) {
    const Sym3 d = deviator(s);
    return 0.5 * (d.xx * d.xx + d.yy * d.yy + d.zz * d.zz) + d.xy * d.xy + d.xz * d.xz +
           d.yz * d.yz;
}

/// Third invariant: det(sigma).
inline double det(const Sym3& s) {
    return s.xx * (s.yy * s.zz - s.yz * s.yz) - s.xy * (s.xy * s.zz - s.yz * s.xz) +
           s.xz * (s.xy * s.yz - s.yy * s.xz);
}

/// Hooke's law for a strain increment de: 2 G de + (K - 2G/3) tr(de) I (isotropic, bulk K,
/// shear G); the elastic trial of the constitutive plugins.
inline Sym3 elastic_increment(const Sym3& de, double K, double G) {
    const double ev = de.trace(), lam = K - 2.0 * G / 3.0;
    return {lam * ev + 2 * G * de.xx,
            lam * ev + 2 * G * de.yy,
            lam * ev + 2 * G * de.zz,
            2 * G * de.xy,
            2 * G * de.xz,
            2 * G * de.yz};
}

/// Jaumann (co-rotational) part of the stress rate, applied over dt (Gray, Monaghan & Swift
/// 2001, eq. 7; Bui et al. 2008, eq. 16), one function for 2D and 3D:
///   sigma += dt (W sigma - sigma W),  W = (L - L^T) / 2,
/// so that a stress carried by a rigid rotation keeps its invariants (to O(dt^2) per step).
/// w holds the three independent spin components W_xy, W_xz, W_yz (W_ab = -W_ba). Written out:
///   d xx = 2 (W_xy s_xy + W_xz s_xz),   d yy = 2 (-W_xy s_xy + W_yz s_yz),
///   d zz = -2 (W_xz s_xz + W_yz s_yz),  d xy = W_xy (s_yy - s_xx) + W_xz s_yz + W_yz s_xz,
///   d xz = W_xz (s_zz - s_xx) + W_xy s_yz - W_yz s_xy,
///   d yz = W_yz (s_zz - s_yy) - W_xy s_xz - W_xz s_xy.
/// Plane strain (W_xz = W_yz = s_xz = s_yz = 0) leaves s_zz, s_xz, s_yz alone and rotates the
/// in-plane part only, with the arithmetic of the 2D engine before this function served both.
inline void jaumann_rotate(Sym3& s, double wxy, double wxz, double wyz, double dt) {
    const Sym3 o = s;
    s.xx = o.xx + dt * 2.0 * wxy * o.xy;
    s.yy = o.yy - dt * 2.0 * wxy * o.xy;
    s.xy = o.xy + dt * wxy * (o.yy - o.xx);
    if (wxz == 0.0 && wyz == 0.0 && o.xz == 0.0 && o.yz == 0.0) return;  // in-plane only
    s.xx += dt * 2.0 * wxz * o.xz;
    s.yy += dt * 2.0 * wyz * o.yz;
    s.zz -= dt * 2.0 * (wxz * o.xz + wyz * o.yz);
    s.xy += dt * (wxz * o.yz + wyz * o.xz);
    s.xz += dt * (wxz * (o.zz - o.xx) + wxy * o.yz - wyz * o.xy);
    s.yz += dt * (wyz * (o.zz - o.yy) - wxy * o.xz - wxz * o.xy);
}

/// The spin components (W_xy, W_xz, W_yz) of a row-major velocity gradient L of kDim x kDim
/// (W = (L - L^T) / 2; plane strain: W_xz = W_yz = 0), for jaumann_rotate.
struct Spin {
    double xy = 0, xz = 0, yz = 0;
};
template <int D>
inline Spin spin_of(const double (&L)[D * D]) {
    if constexpr (D == 2)
        return {0.5 * (L[1] - L[2]), 0.0, 0.0};
    else
        return {0.5 * (L[1] - L[3]), 0.5 * (L[2] - L[6]), 0.5 * (L[5] - L[7])};
}

}  // namespace seisph
