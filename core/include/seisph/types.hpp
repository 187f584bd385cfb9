// Basic types shared by the core and every plugin.
//
// Conventions (binding for all code in seisph):
//  * SI units throughout; angles are radians inside the code (configs give degrees).
//  * Stress: tension positive. The full symmetric 3x3 tensor is kept even in 2D plane
//    strain, where sigma_zz is a state variable and sigma_xz = sigma_yz = 0.
//  * The spatial dimension is a compile-time constant of the core (kDim); loops over
//    coordinates run to kDim so that 3D is an instantiation, not a rewrite. The core and every
//    plugin are compiled once per dimension (libseisph-core.so with SEISPH_DIM=2,
//    libseisph-core-3d.so with 3); seisph picks the one of the case's [case] dimension.
#pragma once

#include <array>
#include <cstdint>

#ifndef SEISPH_DIM
#define SEISPH_DIM 2
#endif

namespace seisph {

inline constexpr int kDim = SEISPH_DIM;
static_assert(kDim == 2 || kDim == 3, "seisph supports 2D (plane strain) and 3D");

using Vec = std::array<double, kDim>;

/// Symmetric 3x3 tensor in Voigt-like order xx, yy, zz, xy, xz, yz.
struct Sym3 {
    double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
    double trace() const { return xx + yy + zz; }
};

/// Stored stress components: xx yy zz xy, and in 3D xz yz. In plane strain (2D) the
/// out-of-plane shears are identically zero and are not stored (16 B per particle).
inline constexpr int kStressComponents = kDim == 2 ? 4 : 6;

/// Particle kinds. Soil is integrated in time; the others are boundary particles whose state
/// a boundary plugin sets: rigid walls, the fixity base that carries the ground motion, and
/// the free-field side particles driven by a one-dimensional free-field column.
enum class Kind : std::uint8_t { soil = 0, wall = 1, fixity = 2, free_field = 3 };

inline constexpr bool is_dynamic(Kind k) {
    return k == Kind::soil;
}

const char* kind_name(Kind k);

}  // namespace seisph
