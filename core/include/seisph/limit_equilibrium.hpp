// Limit-equilibrium slope stability: Bishop's simplified method on circular slip surfaces,
// a grid search for the critical circle, the pseudo-static yield coefficient, and the
// closed-form Culmann and infinite-slope checks (VERIFICATION.md E.15-E.19). Pure library
// code with no SPH in it: it gives the SPH runs an independent factor of safety to be
// compared against.
//
// Coordinates: a plane cross-section (x horizontal, y vertical, up positive), whatever kDim
// the core is built with; in 3D the vertical axis of a Vec is the last one, so a section
// point is kept as its own two-component type rather than a Vec.
//
// Pseudo-static convention: a horizontal force k_h W acts on every slice at the slice's
// centroid, pointing downslope (towards the toe). Its moment about the circle's centre is
// k_h W (y_c - y_g); divided by R it is added to the driving sum next to W sin(alpha). The
// slice's vertical equilibrium, and hence the Bishop normal force, does not change.
#pragma once

#include <vector>

namespace seisph {

struct SectionPoint {
    double x = 0, y = 0;
};

/// A simple slope in plane strain: the ground surface as a polyline with x strictly
/// increasing (e.g. toe level ground, slope face, crest level ground) over a rigid base at
/// y_base that no slip surface may cut. The surface may rise to the right or to the left.
struct SlopeSection {
    std::vector<SectionPoint> surface;
    double y_base = 0;  ///< rigid base; equal to the toe level when there is no foundation layer
    double gamma = 0;   ///< unit weight, N/m^3
    double c = 0;       ///< cohesion, Pa
    double phi = 0;     ///< friction angle, rad
    double ru = 0;      ///< pore pressure ratio u / (gamma h) (Bishop & Morgenstern 1960)

    /// Toe at (0, 0), face rising to the right at angle beta to height H, level ground of
    /// toe_length before the toe and crest_length behind the crest, rigid base
    /// foundation_depth below the toe (0: no foundation layer). Lengths <= 0 pick 3 H.
    static SlopeSection simple(double H, double beta, double gamma, double c, double phi,
                               double foundation_depth = 0, double toe_length = 0,
                               double crest_length = 0);

    /// Throws InputError unless the section can be analysed (x increasing, surface above
    /// the base, gamma > 0, c >= 0, 0 <= phi < 90 deg).
    void validate() const;
    double surface_y(double x) const;  ///< linear interpolation; clamped beyond the ends
    bool rises_to_the_right() const { return surface.back().y > surface.front().y; }
    SectionPoint toe() const;    ///< foot of the face: the lowest vertex next to the face
    SectionPoint crest() const;  ///< top of the face
    double height() const { return crest().y - toe().y; }
};

struct SlipCircle {
    double xc = 0, yc = 0, R = 0;
};

struct BishopOptions {
    int n_slices = 50;
    double k_h = 0;  ///< horizontal seismic coefficient (pseudo-static), see the header comment
    /// A circle is rejected where a slice with a negative base angle has m_alpha below this
    /// (Whitman & Bailey 1967 use 0.2): there the normal force blows up and FS is spurious.
    double m_alpha_min = 0.2;
    double tolerance = 1e-10;  ///< on the change of FS between fixed-point iterations
    int max_iterations = 500;
};

enum class CircleStatus {
    ok,
    no_slip_mass,   ///< the lower arc does not cut the surface twice around one soil mass
    below_base,     ///< the arc passes below the rigid base
    no_driving,     ///< driving moment <= 0: the mass would not move towards the toe
    small_m_alpha,  ///< m_alpha below BishopOptions::m_alpha_min
    not_converged,
};
const char* circle_status_name(CircleStatus s);

struct BishopResult {
    CircleStatus status = CircleStatus::no_slip_mass;
    double fs = 0;
    SlipCircle circle;
    double x_entry = 0, x_exit = 0;  ///< where the arc leaves the surface (x_entry < x_exit)
    int iterations = 0;
    bool ok() const { return status == CircleStatus::ok; }
};

/// Bishop's simplified FS of one circle (Bishop 1955): fixed-point iteration on
/// FS = sum[(c b + (W - u b) tan phi) / m_alpha] / sum[W sin alpha + k_h W (y_c - y_g) / R].
BishopResult bishop_fs(const SlopeSection& slope, const SlipCircle& circle,
                       const BishopOptions& opt = {});

/// Where the search looks: a box of centres (nx x ny), and per centre the circle through the
/// toe, the circle tangent to the rigid base and (radius_sweep) n_radii radii from the circle
/// just reaching the surface to the larger of those two. Each refinement
/// re-grids a box of +-2 spacings around the best circle found so far, which may move
/// the search outside the first box.
struct CircleSearch {
    double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
    int nx = 16, ny = 16, n_radii = 16;
    int refinements = 5;
    bool toe_circles = true;
    bool base_tangent_circles = true;
    bool radius_sweep = true;  ///< false: toe and/or base-tangent circles only
};

/// Defaults for a slope of height H with toe and crest as in SlopeSection: centres from H
/// beyond the toe to H beyond the crest, from H/2 above the toe to 4 H above the crest.
CircleSearch default_circle_search(const SlopeSection& slope);

/// The critical (minimum-FS) circle. status != ok when no circle in the search was valid.
BishopResult bishop_search(const SlopeSection& slope, const BishopOptions& opt,
                           const CircleSearch& search);
BishopResult bishop_search(const SlopeSection& slope, const BishopOptions& opt = {});

/// Yield coefficient: the k_h at which the searched minimum FS is 1, by bisection to
/// k_tolerance; 0 where the slope does not stand under gravity (FS(0) <= 1).
double yield_coefficient(const SlopeSection& slope, const BishopOptions& opt,
                         const CircleSearch& search, double k_tolerance = 1e-5);
double yield_coefficient(const SlopeSection& slope, const BishopOptions& opt = {},
                         double k_tolerance = 1e-5);

/// Culmann critical height of a planar wedge through the toe (Culmann 1866; Taylor 1948):
/// H_c = (4 c / gamma) sin(beta) cos(phi) / (1 - cos(beta - phi)). Infinite for beta <= phi.
double culmann_critical_height(double c, double gamma, double phi, double beta);

/// Dry infinite slope, slip plane at depth z parallel to the surface (Taylor 1948; Duncan &
/// Wright 2005, ch. 6): FS = c / (gamma z cos^2 beta tan beta) + tan phi / tan beta.
double infinite_slope_fs(double c, double gamma, double phi, double beta, double z);

}  // namespace seisph
