// A case: the validated, fully resolved description of a simulation, built from TOML.
// Every value here has been checked where it entered (config.cpp); the engine trusts it.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "seisph/kernel.hpp"
#include "seisph/params.hpp"
#include "seisph/types.hpp"

namespace seisph {

class Registry;

struct MaterialCase {
    std::string name;
    double density = 0;
    std::string model;                          ///< default model
    std::map<std::string, ParamValues> params;  ///< per model used with this material
};

/// A generated slope (shape = "slope", seisph/geometry.hpp) as declared, kept beside its
/// polygon for what reads the slope as a slope (a study's limit equilibrium).
struct SlopeShape {
    double height = 0;          ///< m
    double angle = 0;           ///< rad (declared in degrees)
    double crest_length = 0;    ///< m
    double toe_length = 0;      ///< m
    double base_thickness = 0;  ///< m
    double x0 = 0;              ///< m
};

struct BodyCase {
    std::string name;
    std::string material;
    std::vector<Vec> polygon;  ///< rectangles are stored as 4-vertex polygons
    Vec velocity{};            ///< initial velocity
    std::optional<SlopeShape> slope;  ///< shape = "slope": its parameters
};

struct BoundaryCase {
    std::string name;
    std::string type;  ///< plugin name
    ParamValues params;
};

/// Rayleigh damping of a stage: C = alpha_M M + beta_K K, the damping ratio `ratio` at the two
/// frequencies f_a and f_b (Hz): alpha_M = 2 xi w_a w_b / (w_a + w_b), beta_K = 2 xi / (w_a + w_b),
/// xi(f) = alpha_M / (2 w) + beta_K w / 2 (Engine::rayleigh resolves "auto" from f1).
struct RayleighCase {
    bool on = false;
    double ratio = 0;  ///< xi at f_a and f_b (-)
    bool auto_frequencies =
        false;                ///< frequencies = "auto": f_a = f1 of the stage, f_b = multiple f1
    double f_a = 0, f_b = 0;  ///< Hz, as given (auto: 0 until resolved)
    double multiple = 3;      ///< "auto": f_b / f_a
    /// stiffness = "elastic": beta_K acts on the elastic strain rate (C^-1 of the stress rate
    /// the model returned); "total": on the whole strain rate D.
    bool stiffness_elastic = true;
};

struct StageCase {
    std::string name;
    double duration = 0;
    bool damping_critical = false;              ///< damping = "critical": 2*omega_1 of the deposit
    double damping = 0;                         ///< mass-proportional damping coefficient (1/s)
    RayleighCase rayleigh;                      ///< on top of `damping` (dynamic stages)
    std::map<std::string, std::string> models;  ///< material -> model for this stage
    bool reset_displacement = false;  ///< displacement is measured from the end of this stage
    /// names of [ground_motions.NAME] entries shaking the base together (their sum: e.g. a
    /// horizontal and a vertical component); empty = no shaking
    std::vector<std::string> ground_motions;
    bool shaken() const { return !ground_motions.empty(); }
    /// "kobe" or "h + v": the motions as the plan and messages name them
    std::string motion_label() const {
        std::string l;
        for (const auto& g : ground_motions) l += (l.empty() ? "" : " + ") + g;
        return l;
    }
    /// End the stage early once the soil's kinetic energy stays below this fraction of its
    /// stage peak (Engine::run states the rule); 0 = off. Not with a ground motion.
    double stop_at_rest = 0;
};

struct MonitorCase {
    std::string name;
    Vec position{};
};

struct OutputCase {
    double snapshot_interval = 0;  ///< s between VTK snapshots; 0 = final only
    double monitor_interval = 0;   ///< s between monitor samples; 0 = every step
    std::string png_field = "displacement";
    bool particles_csv = true;
    double checkpoint_interval = 0;  ///< simulated s between checkpoints; 0 = off
    double checkpoint_wall_s = 0;    ///< wall-clock s between checkpoints; 0 = off
};

/// k L of the first bending mode of a clamped-free beam (the root of 1 + cos kL cosh kL = 0).
inline constexpr double kCantileverFirstModeKL = 1.875104068711961;

struct InitialCase {
    std::string stress = "zero";  ///< "zero" | "k0"
    std::optional<double> k0;     ///< default nu/(1-nu) of the material
    // Gaussian velocity pulse (wave tests): v_axis = amplitude * exp(-((x_axis - centre)/width)^2 /
    // 2)
    bool pulse = false;
    int pulse_axis = 0;
    int pulse_component = 0;  ///< the velocity component: the axis (a P wave) or across it (S)
    double pulse_centre = 0, pulse_width = 1, pulse_amplitude = 0;
    // First bending mode of a clamped-free beam along x (Gray, Monaghan & Swift 2001):
    // v_y = A [M (cos kx - cosh kx) - N (sin kx - sinh kx)] / Q, x from the clamp, kL = 1.8751
    bool cantilever = false;
    double cantilever_clamp_x = 0, cantilever_length = 1, cantilever_amplitude = 0;
};

/// Post-processing asked for by the case (metrics in summary.json).
struct PostCase {
    bool failure_angle = false;  ///< angle of the line separating moved from static soil
    double moved_threshold = 0;  ///< m; 0 = dx
    double runout_origin = 0;    ///< x from which runout_m is measured
    /// m: deposit thicknesses (soil area per unit length, in bins of front_bin) at which
    /// front_at_thickness_m reports the front; empty = none
    std::vector<double> front_thickness;
    double front_bin = 0;  ///< m; 0 = 4 spacings
    /// The primary slip surface (primary_slip = { time, thresholds }): at the first monitor
    /// sample at or after this time (s; 0 = off), the line between moving soil (speed above
    /// threshold times the soil's peak speed) and resting soil; one angle per threshold.
    double primary_slip_time = 0;
    std::vector<double> primary_slip_thresholds;
    double pga_lowpass_hz = 50;  ///< PGA from monitor velocities low-passed here (0 = raw)
    std::vector<double> thresholds{0.1, 0.2, 0.3, 0.4};  ///< m, for sliding_volume_m3
    double slip_threshold = 0.2;  ///< m: the slip surface by displacement bounds |u| > this
    double slip_strain =
        0;  ///< shear strain bounding the sheared region; 0 = half its 99th percentile
    double seismic_coefficient = 0;  ///< k_h of the pseudo-static Bishop FS; 0 = skip
    /// moment magnitude of the event (Bray & Travasarou 2007); 0 = not given
    double magnitude = 0;
    std::map<std::string, double> pga_reference;  ///< monitor -> published PGA amplification
    std::string pga_reference_source;
};

/// Numerical stabilisation (VERIFICATION.md D). "auto" turns an option on when an active
/// model declares it needs it (ModelTraits).
/// The stabilisation switches, parsed from their strings once (config.cpp).
enum class Switch { automatic, on, off };                      ///< "auto" | "on" | "off"
enum class ArtificialStressForm { gray, consistent };          ///< "gray" | "consistent"
enum class Regularisation { automatic, mls, shepard, off };    ///< "auto" | "mls" | "shepard" | "off"

struct StabilisationCase {
    /// Monaghan 2000, Gray et al. 2001; automatic: on when a model declares tension
    Switch artificial_stress = Switch::automatic;
    double as_epsilon = 0.3;
    double as_n = 0;  ///< exponent; 0 = W(0)/W(dx) (Bui et al. 2008)
    /// gray: f^n (R_i + R_j) as in Gray et al. 2001; consistent: (f^n - kappa)(R_i + R_j),
    /// kappa the lattice's first-moment ratio, so that a linear stress field gets no artificial
    /// force
    ArtificialStressForm as_form = ArtificialStressForm::gray;
    /// automatic: MLS when a model declares plastic flow
    Regularisation regularisation = Regularisation::automatic;
    int regularisation_every = 40;        ///< steps between stress regularisations
    double xsph = 0;                      ///< XSPH epsilon (0 = off)
};

struct GroundMotionCase {
    std::string name;
    std::string type;  ///< plugin name
    ParamValues params;
};

struct VerificationCase {
    std::string kind = "none";  ///< "none" | "geostatic" | "p_wave" | "cantilever_period" |
                                ///< "harmonic_amplification" | "resonance"
    double tolerance = 0.02;
    std::vector<std::string> monitors;  ///< p_wave: two monitors along the path
    double surface_margin_h = 2.0;      ///< geostatic: "interior" is this many h from a surface
    double surface_tolerance = 0.05;    ///< geostatic: L2 within the margin of a wall
    std::vector<double> window;  ///< harmonic_amplification: [t0, t1] (s); resonance: [f0, f1] (Hz)
};

struct Case {
    std::string name;
    std::filesystem::path source;

    // discretisation
    double dx = 0;
    double h_factor = 1.2;
    KernelType kernel = KernelType::cubic_spline;
    double skin_factor = 0.1;  ///< Verlet skin as a fraction of h
    double jitter = 0;         ///< random initial offsets, as a fraction of dx (stability tests)
    bool gradient_correction = true;       ///< corrected kernel gradient for the velocity gradient
    bool momentum_correction = false;      ///< the same in the momentum equation's stress term
    bool second_order_correction = false;  ///< subtract the corrected gradient's second-order bias
    long long jitter_seed = 1;

    // physics
    Vec gravity{};
    double av_alpha = 0.1, av_beta = 0.0;

    // time
    double cfl = 0.2;         ///< dt <= cfl * h / (c + |v|max)
    double force_cfl = 0.25;  ///< dt <= force_cfl * sqrt(h / |a|max)
    std::optional<double> fixed_dt;
    Vec domain_lo{}, domain_hi{};  ///< soil leaving this box ends the run (left_domain)

    std::vector<MaterialCase> materials;
    std::vector<BodyCase> bodies;
    std::vector<BoundaryCase> boundaries;
    std::vector<GroundMotionCase> ground_motions;
    StabilisationCase stabilisation;
    std::vector<StageCase> stages;
    std::vector<MonitorCase> monitors;
    OutputCase output;
    InitialCase initial;
    VerificationCase verification;
    PostCase post;

    std::string resolved_toml;          ///< the case with every default filled in
    std::vector<std::string> warnings;  ///< accepted but worth telling the user

    double h() const { return h_factor * dx; }
    int material_index(const std::string& name) const;
};

/// An override from the command line: dotted key path (with [i] for arrays) = TOML value.
struct Override {
    std::string key, value;
};

/// Parse and validate a case file. Throws InputError (exit 2) with the key's full path,
/// the value and what is valid. The registry is used to load the plugins the case names and
/// to validate their parameters.
Case load_case(const std::filesystem::path& file, const std::vector<Override>& overrides,
               Registry& registry);
Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::vector<Override>& overrides, Registry& registry);

}  // namespace seisph
