// Post-processing: metrics of a run (DESIGN.md section 5) and the closed-form verification
// checks. The metrics work on a plain struct of particle arrays (PostParticles) that both a
// live Engine and a finished run's files (particles/final.csv, monitors.csv) fill, so that
// `seisph post RUN_DIR` recomputes exactly what the run wrote. The verification checks work
// on the engine's state. Only write_post_files writes anything.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "seisph/json.hpp"
#include "seisph/limit_equilibrium.hpp"
#include "seisph/motion.hpp"
#include "seisph/types.hpp"

namespace seisph {

class Engine;

struct MonitorSeries {
    std::string name;
    std::uint32_t particle_id = 0;
    std::vector<double> t, x, y, ux, uy, vx, vy, ax, ay;
};

struct Case;

/// The particle state the metrics need. Rows are in original-id order (as particles/final.csv).
struct PostParticles {
    double time = 0;  ///< simulated time of the state
    std::vector<Kind> kind;
    std::vector<std::string> group;  ///< material name (soil) or boundary name, as in the CSV
    std::vector<int> material;       ///< case material index of soil particles, -1 otherwise
    std::array<std::vector<double>, kDim> pos, pos0, u,
        vel;  ///< u: from the displacement reference
    std::vector<double> mass, density, eps_p;
    std::array<std::vector<double>, 4> stress;  ///< sxx, syy, szz, sxy
    bool has_eps_p = false;  ///< some model keeps eps_p (from a CSV: some eps_p != 0)
    std::size_t size() const { return kind.size(); }
};

/// The engine's state, in original-id order.
PostParticles post_particles(const Engine& e);
/// particles/final.csv of a run (2D only). InputError naming the file and line when it is
/// missing or malformed. Masses are density * dx^dim, as the engine sets them.
PostParticles read_particles_csv(const std::filesystem::path& file, const Case& c);
/// monitors.csv of a run: the monitors of the case in order; the base input (monitor
/// "base_input") into `base` and the sliding mass's means ("sliding_mass") into `*sliding`
/// when present.
std::vector<MonitorSeries> read_monitors_csv(const std::filesystem::path& file, const Case& c,
                                             MonitorSeries& base, MonitorSeries* sliding = nullptr);
/// input_motion.csv of a run (write_input_motion_csv); InputError naming the file and line.
motion::InputMotion read_input_motion_csv(const std::filesystem::path& file);

/// Values of a named quantity ("displacement", "ux", "syy", ... as [output] png_field).
std::vector<double> particle_quantity(const PostParticles& p, const std::string& name);

/// A potential slip surface: a polyline in the initial configuration, x increasing.
struct SlipSurface {
    std::string method;  ///< "max_shear_strain" | "displacement"
    std::vector<double> x, y;
};

/// Limit equilibrium of a slope case (Bishop simplified, critical circle by grid search).
struct SlopeLimitEquilibrium {
    bool applicable = false;
    std::string reason;  ///< why not, when not applicable
    std::string body;
    SlopeSection section;
    double height = 0, angle_deg = 0;
    BishopResult critical;               ///< static
    std::optional<BishopResult> pseudo;  ///< at [post] seismic_coefficient (k_h > 0)
    double k_h = 0;
    double k_y = 0;  ///< yield coefficient (0 when FS_static <= 1)
    /// The critical circle at k_h = k_y: the mass that the Newmark block stands for (status not
    /// ok when k_y = 0).
    BishopResult yield;
    double culmann_height = 0;
};

/// Soil particles (by original id) whose initial position lies inside the critical circle at
/// the yield coefficient: the sliding mass whose mean motion a shaken slope run records as the
/// "sliding_mass" series. Empty unless le is applicable with k_y > 0.
std::vector<std::uint8_t> sliding_mass_members(
    const SlopeLimitEquilibrium& le, std::span<const Kind> kind_by_id,
    const std::array<std::vector<double>, kDim>& pos0_by_id);
/// For a case with a body recognisable as a slope (shape = "slope", or a polygon whose upper
/// outline rises monotonically from a toe to a crest) of a material with friction_angle and
/// cohesion; otherwise applicable = false with the reason.
SlopeLimitEquilibrium slope_limit_equilibrium(const Case& c);

/// Everything post-processing derives from a state; metrics is summary.json's "metrics".
struct PostResult {
    Json metrics = Json::object();
    std::vector<double> shear_strain;   ///< per particle (0 for boundary particles)
    std::vector<std::uint8_t> sheared;  ///< shear_strain >= the slip strain threshold (soil)
    std::vector<std::uint8_t> moved;    ///< |u| > [post] slip_threshold (soil)
    std::string strain_field;           ///< "eps_p" | "shear_strain" (from the displacement)
    double strain_threshold = 0;
    SlipSurface by_strain, by_displacement;
    SlopeLimitEquilibrium le;
    std::string newmark_note;  ///< how the Newmark displacement was obtained, or why it is n/a
    /// Where a shaken slope's displacement comes from (metrics "displacement_origin"): the
    /// histories behind sliding_mass.png. Empty unless a sliding mass and an input are known.
    struct Origin {
        double a_y = 0;  ///< m/s^2
        std::vector<double> t,
            d_sph;              ///< the sliding mass's displacement along its final direction
        double t0 = 0, dt = 0;  ///< the input's grid
        std::vector<double> a_in, husid;       ///< input acceleration; Husid curve normalised to 1
        std::vector<double> rigid, decoupled;  ///< Newmark displacement on the input's grid
        std::vector<double> k_ave;  ///< the mass's mean horizontal acceleration, downslope (m/s^2)
    } origin;
    /// 5 %-damped pseudo-acceleration spectra of the input and the monitors (spectra.png).
    struct Spectra {
        std::vector<double> periods;  ///< s
        std::vector<std::string> names;
        std::vector<std::vector<double>> sa;  ///< m/s^2, one per name
        /// Husid curves (cumulative Arias intensity, m/s) of the same series, from t0 every dt
        std::vector<double> t0, dt;
        std::vector<std::vector<double>> husid;
    } spectra;
};

/// Metrics and slip surfaces of a state. `base` is the recorded base motion at the monitor
/// samples (empty without shaking); `le` the case's limit equilibrium (computed once per case);
/// `sliding` the sliding mass's means (RunWriter::sliding_mass; may be empty); `input` the
/// applied base acceleration on its own grid (input_motion.csv). Without `input` (a run
/// written before input_motion.csv existed) the input is read from `base`, and says so.
PostResult post_process(const Case& c, const PostParticles& p,
                        const std::vector<MonitorSeries>& monitors, const MonitorSeries& base,
                        const SlopeLimitEquilibrium& le, const MonitorSeries& sliding = {},
                        const motion::InputMotion* input = nullptr);

/// slip_surface.csv, final_<png_field>.png, sliding_mass_<thr>m.png, slip_surfaces.png,
/// monitors.png, report.md. `summary` supplies the run's status for the report.
/// With PostResult::origin: sliding_mass.png (base acceleration against +-a_y, the mass's
/// displacement beside the Newmark blocks', the Husid curve beside it); with spectra:
/// spectra.png and arias.png.
void write_post_files(const std::filesystem::path& dir, const Case& c, const PostParticles& p,
                      const std::vector<MonitorSeries>& monitors, const MonitorSeries& base,
                      const PostResult& r, const std::string& status);

/// The damping each stage of a case uses, as one line ("geostatic critical mass-proportional;
/// shaking Rayleigh 5 % at f1 and 3 f1; ..."), for report.md and the study's report.
std::string stage_damping_text(const Case& c);

/// Metrics every run reports: max_displacement_m, influence_range_m, final_height_m, ...
Json run_metrics(const Engine& e);
Json run_metrics(const Case& c, const PostParticles& p);

/// Angle (degrees) of the line between moved and static soil, in the initial configuration.
double failure_angle_deg(const Engine& e);
double failure_angle_deg(const Case& c, const PostParticles& p);
/// The primary slip surface of the state `p` ([post] primary_slip): soil moving faster than
/// threshold |v|max is "moving", the rest "resting". Per row of particles (current positions,
/// rows dx high), the boundary is midway between the first moving particle from the low-x side
/// (the wall of a collapse) and the last resting particle before it; a least-squares line
/// x = a + b y through the boundaries of the rows in the middle 80 % of the soil's height
/// gives the angle to the horizontal, atan(1 / |b|). Returns {time_s, peak_speed_m_s,
/// angle_deg: {threshold: degrees or null}, rows: {threshold: rows fitted}}.
Json primary_slip_metrics(const Case& c, const PostParticles& p);
}  // namespace seisph
