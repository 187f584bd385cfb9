// Building blocks for boundary plugins made of particle layers (rigid walls, the fixity base):
// generating the layers around a box, and extrapolating the soil's state onto them.
// They live in the core so that every wall-like boundary shares one implementation.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "seisph/plugin.hpp"

namespace seisph {

// Sides of the box: bottom and top across the vertical axis (kDim - 1: y in 2D, z in 3D), left
// and right across x, and in 3D front and back across y.
enum WallSide {
    wall_bottom = 0,
    wall_top = 1,
    wall_left = 2,
    wall_right = 3,
    wall_front = 4,
    wall_back = 5
};
inline constexpr int wall_side_count = kDim == 2 ? 4 : 6;
const char* wall_side_name(int side);
int wall_side_from_name(const std::string& name);  ///< -1 when unknown

struct WallLayers {
    Vec lo{}, hi{};                        ///< inner faces of the box (the soil side)
    bool sides[wall_side_count] = {};      ///< which sides to build
    bool free_slip[wall_side_count] = {};  ///< per side (copy into WallExtrapolation::free_slip)
    int layers = 3;
    double density = 0;
    Kind kind = Kind::wall;
};

/// The box a wall-like boundary builds around: the configured corners (two kDim lists), or
/// the bodies' bounding box when both are empty.
void wall_box(const std::vector<double>& lo_param, const std::vector<double>& hi_param,
              const SceneInfo& scene, Vec& lo, Vec& hi);
/// Declarations of the parameters every layered wall takes: min, max (the box, default around
/// all bodies), sides (with this default), layers, density.
std::vector<ParamSpec> wall_box_params(std::vector<std::string> default_sides,
                                       const std::string& sides_doc);

/// Layers that cover the kernel support when `requested` is 0.
int wall_layer_count(int requested, const SceneInfo& scene);
/// Density of wall particles: `requested`, or the densest body's when it is 0.
double wall_density(double requested, const SceneInfo& scene);

/// Append the layers (base and lid span the corners). Sets pos, pos0, rho, mass, the unit
/// normal into the soil and the depth below the wall surface (field::wall_distance, if
/// registered). Returns the count added.
std::size_t add_wall_layers(ParticleStore& ps, const WallLayers& w, std::uint16_t group, double dx,
                            FieldId normal_field);

/// The side a layer particle belongs to, from its normal into the soil: base and lid (whose
/// corner particles have diagonal normals) by the normal's vertical part, side walls by the
/// horizontal one. Per-side settings therefore need no per-particle field.
inline int wall_side_of_normal(double nx, double ny) {
    if (ny > 0.5) return wall_bottom;
    if (ny < -0.5) return wall_top;
    return nx > 0 ? wall_left : wall_right;
}

/// 3D: the normal (nx, ny, nz), z vertical. Edge and corner particles carry the normalised sum
/// of the faces' normals; they belong to the base or lid first, then to left or right.
inline int wall_side_of_normal(double nx, double ny, double nz) {
    if (nz > 0.5) return wall_bottom;
    if (nz < -0.5) return wall_top;
    if (std::abs(nx) > 0.5) return nx > 0 ? wall_left : wall_right;
    return ny > 0 ? wall_front : wall_back;
}

/// The side (low or high) of axis a (0 x, 1 y in 3D, kDim - 1 vertical) that a normal
/// component of sign `positive` into the soil points away from.
inline int wall_side_of_axis(int a, bool positive) {
    if (a == kDim - 1) return positive ? wall_bottom : wall_top;
    if (a == 0) return positive ? wall_left : wall_right;
    return positive ? wall_front : wall_back;
}

/// A corner particle of a box (beyond two adjacent faces at once, where base or lid meets a
/// side wall) carries the diagonal normal (+-1, +-1) / sqrt 2; a face particle an axis-aligned
/// one. True for a corner, with the two faces it lies beyond: the one whose normal is along x
/// (left or right) and the one along y (bottom or top).
inline bool wall_corner_of_normal(double nx, double ny, int& x_face, int& y_face) {
    if (!(std::abs(nx) > 0.5 && std::abs(ny) > 0.5)) return false;
    x_face = nx > 0 ? wall_left : wall_right;
    y_face = ny > 0 ? wall_bottom : wall_top;
    return true;
}

/// How wall particles take their state from the soil (after Adami, Hu & Adams 2012,
/// JCP 231:7057, generalised to the full stress tensor):
///   sigma_w = [sum_f sigma_f W_wf - (g - a_w) . sum_f rho_f (x_w - x_f) W_wf I] / sum_f W_wf.
/// Velocity: mirrored about the wall's own velocity (no-slip: both components; free-slip:
/// the normal one, with the normal-tangential shear stress mirrored to zero traction), or
/// set to the wall velocity itself (for Morris-type boundaries, eq. 11 of the paper).
/// A box corner particle (wall_corner_of_normal) is the image of the soil through both faces
/// at once, not a mirror about its diagonal normal (which would swap sigma_xx and sigma_yy
/// and turn (v_x, v_y) into (-v_y, -v_x)): each face holds its normal velocity component at
/// zero, so both components are mirrored whatever the slip; the shear stress is odd across a
/// free-slip face and even across a no-slip one, so sigma_xy is mirrored when exactly one of
/// the two faces is free-slip; the normal stresses are never mirrored.
struct WallExtrapolation {
    FieldId normal = -1;
    bool free_slip[wall_side_count] = {};  ///< per side (wall_side_of_normal); default no-slip
    bool mirror_velocity = true;           ///< false: v_w = wall_velocity (unless copy_velocity)
    bool copy_velocity = false;            ///< v_w = the soil's velocity (no kinematic constraint)
    Vec wall_velocity{};
    Vec wall_acceleration{};
};

void extrapolate_wall(const BoundaryStep& st, const WallExtrapolation& w, bool with_stress);

}  // namespace seisph
