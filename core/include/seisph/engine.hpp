// The engine: particles + plugins + the time loop. No file I/O happens here; writers observe
// the engine through RunObserver (config -> case -> engine -> writers -> files).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/neighbours.hpp"
#include "seisph/particles.hpp"
#include "seisph/plugin.hpp"

namespace seisph {

class Registry;
class RankComm;

/// Wall-clock seconds per phase of the step.
struct PhaseTimers {
    static constexpr int count = 7;
    static constexpr std::array<const char*, count> names = {
        "neighbour_search", "boundaries", "interactions", "constitutive",
        "integration",      "output",     "setup"};
    enum Phase { neighbours, boundaries, interactions, constitutive, integration, output, setup };
    std::array<double, count> seconds{};
};

struct RunStats {
    std::size_t steps = 0;
    double sim_time = 0;
    double wall_s = 0;
    std::size_t dynamic_particles = 0;
    std::size_t neighbour_rebuilds = 0;
    double min_dt = 0, max_dt = 0;
    PhaseTimers timers;
};

/// A run across MPI ranks (Engine::distribute): this rank's seconds in each kind of
/// communication (waiting for the others included: the imbalance shows there) and the balance
/// of the last neighbour rebuild (summary.json "mpi").
struct RankReport {
    int ranks = 1;
    double exchange_s = 0;  ///< the step's ghost exchanges
    double reduce_s = 0;    ///< global reductions: dt, vmax / amax, the health flags, rebuild test
    double rebuild_s = 0;   ///< neighbour rebuilds: migration, ghost plan, lists
    double gather_s = 0;    ///< to rank 0: the global view (outputs), the kinetic energy
    double imbalance = 1;   ///< most owned particles on a rank / the mean, at the last rebuild
    std::uint64_t ghosts = 0;        ///< ghosts on all ranks together, at the last rebuild
    std::uint64_t rebalances = 0;    ///< rebuilds that bisected the particles anew
    double rebalance_threshold = 0;  ///< the imbalance above which a rebuild rebalances
};

class Engine;

/// Called by the engine; writers and post-processing implement it.
class RunObserver {
  public:
    virtual ~RunObserver() = default;
    virtual void on_start(const Engine&) {}
    virtual void on_monitor_sample(const Engine&) {}
    virtual void on_snapshot(const Engine&) {}
    virtual void on_stage_end(const Engine&, int /*stage*/) {}
    virtual void on_progress(const Engine&, double /*fraction*/) {}
    /// A checkpoint is due ([output] checkpoint_interval / checkpoint_wall_s, an interruption,
    /// or the end of a run that checkpoints): the observer saves Engine::save_state.
    virtual void on_checkpoint(const Engine&) {}
};

/// How a run is steered from outside (signals, tests).
struct RunControl {
    /// Checked between steps: nonzero asks for a checkpoint and an early return (SIGINT/SIGTERM).
    const std::atomic<int>* stop = nullptr;
    /// Testing: act as if interrupted once this many steps (in all) are done; 0 = never.
    std::size_t stop_after_steps = 0;
    /// Called after every step (testing hooks).
    std::function<void(const Engine&)> after_step;
};

enum class RunEnd { finished, interrupted };

/// How each stage ended (summary.json "stages").
struct StageReport {
    std::string name;
    double t_start = 0, t_end = 0;
    bool stopped_at_rest = false;                            ///< ended early by stop_at_rest
    double peak_kinetic_energy = 0, end_kinetic_energy = 0;  ///< J (per m in 2D), with stop_at_rest
};

/// The first time, step and particle at which the run went numerically wrong.
struct Failure {
    double t = 0;
    std::size_t step = 0;
    std::uint32_t particle_id = 0;
    std::string what;
};

/// Rayleigh damping of a stage resolved on the model (StageCase::rayleigh).
struct RayleighDamping {
    bool on = false;
    double ratio = 0;          ///< xi at f_a and f_b
    double f_a = 0, f_b = 0;   ///< Hz ("auto": f1 = 1 / fundamental_period and multiple f1)
    double alpha = 0;          ///< alpha_M = 2 xi w_a w_b / (w_a + w_b) (1/s)
    double beta = 0;           ///< beta_K = 2 xi / (w_a + w_b) (s)
    double xi_max = 0;         ///< beta_K w_max / 2 at the highest resolved frequency
    double dt_factor = 1;      ///< sqrt(1 + xi_max^2) - xi_max: the stable step's reduction
    bool elastic_rate = true;  ///< beta_K on the elastic strain rate (stiffness = "elastic")
    /// Damping ratio at frequency f (Hz): alpha_M / (2 w) + beta_K w / 2.
    double ratio_at(double f) const;
};

/// The phases of one step, in the order they run. Engine::step runs the list that
/// Engine::step_phases gives for the stage, and `seisph check`'s plan (Engine::plan) prints the
/// same list, so that the plan cannot say one thing and the step do another.
enum class StepPhase : std::uint8_t {
    neighbour_search,       ///< rebuild the lists when a particle moved more than skin/2
    time_step,              ///< dt (adaptive or fixed), clipped to the stage's end
    viscous_stress,         ///< Rayleigh stiffness part added to the stress (beta_K > 0)
    boundaries_pre,         ///< boundaries' pre_interaction: virtual state for the forces
    artificial_stress,      ///< R_i of each soil particle (Gray et al. 2001)
    gradient_correction,    ///< C^-1 (momentum_correction) and the second-order moments
    forces,                 ///< momentum, paper eq. 5
    restore_stress,         ///< the stored stress back (after viscous_stress)
    kick,                   ///< v += dt a
    boundaries_after_kick,  ///< boundaries' after_kick: virtual velocity from the kicked soil
    rates,                  ///< velocity gradient and continuity (paper eq. 4)
    stress,                 ///< Jaumann rotation, then each material's model
    regularisation,         ///< Shepard / MLS stress filter, every N steps
    check_state,            ///< non-finite stress is a numerical failure
    drift,                  ///< x += dt v, rho += dt drho
    boundaries_post,        ///< boundaries' post_integration: their motion
};
const char* step_phase_name(StepPhase p);

class Engine {
  public:
    Engine(const Case& c, Registry& registry);
    ~Engine();

    /// Run all stages (from where a loaded checkpoint left off). Throws NumericalError after
    /// on_snapshot has seen the last good state; returns interrupted when control.stop was set
    /// (after on_checkpoint).
    RunEnd run(RunObserver& observer, const RunControl& control = {});

    /// Checkpoint state: everything that is not re-derived from the case (every particle field,
    /// time, step, counters, neighbour-list reference, stage progress, plugin state).
    void save_state(std::vector<std::uint8_t>& out) const;
    /// Restore a state written by save_state for the same case (throws InputError when it does
    /// not fit this case). The next run() continues from it.
    void load_state(std::span<const std::uint8_t> in);
    bool resumed() const { return resumed_; }
    const std::vector<StageReport>& stage_reports() const { return stage_reports_; }
    /// Fundamental shear period 4 H / Vs of the deepest soil column in stage s (s).
    double fundamental_period(int s) const;
    /// Kinetic energy of the soil (J; per metre in 2D).
    double kinetic_energy() const;

    /// Spread the run over the ranks of `comm` (mpirun, issue 21): every rank builds the same
    /// engine from the case, then keeps its part of the particles (recursive coordinate
    /// bisection) with the ghosts its pair loops read after them. Call once, before run(); the
    /// steps then give the single-process result bit for bit (README, "MPI domain
    /// decomposition"). Observers run on rank 0 only, on a view holding every particle in the
    /// single-process order (with_global_view).
    void distribute(RankComm& comm);
    bool distributed() const { return dist_ != nullptr; }
    /// This rank (0 without distribute).
    int rank() const;
    /// The communication and balance of a run across ranks; nullopt in one process.
    std::optional<RankReport> rank_report() const;
    /// Collective over the ranks: f runs on rank 0 with every particle in this engine's store,
    /// in the order one process would hold them, and the store back as it was after it (the
    /// writers' final outputs). One process: f() at once.
    void with_global_view(const std::function<void()>& f);

    /// One step of the current stage (exposed for tests and benchmarks); the adaptive step
    /// is clipped so that time does not pass `until`.
    void step(double until = std::numeric_limits<double>::infinity());
    /// Prepare stage s (models, damping, reference positions) without stepping.
    void begin_stage(int s);

    const Case& config() const { return case_; }
    ParticleStore& particles() { return ps_; }
    const ParticleStore& particles() const { return ps_; }
    const NeighbourSearch& neighbours() const { return *search_; }
    const RunStats& stats() const { return stats_; }
    double time() const { return t_; }
    double dt() const { return dt_; }
    int stage() const { return stage_; }
    double end_time() const;
    /// A lower bound on the steps of the whole run: each stage's duration over the largest step
    /// it can take (the fixed dt, or the adaptive step at rest, cfl h / c_p, times the stage's
    /// Rayleigh factor).
    double planned_steps() const;
    /// Warnings about the scene found while setting it up (e.g. a boundary touching no body).
    const std::vector<std::string>& warnings() const { return warnings_; }
    /// The keys that set the step, for messages: "time.dt = ..." or the adaptive rule with the
    /// stiffest material's young_modulus and density.
    std::string step_keys() const;
    double smoothing_length() const { return h_; }
    double sound_speed() const { return c_max_; }
    /// Current index of the particle with original id `id`: kept up to date for the monitor
    /// particles; any other id is searched for (O(N)).
    std::uint32_t index_of(std::uint32_t id) const;
    /// Original ids of the monitor particles (nearest soil particle to each monitor point).
    const std::vector<std::uint32_t>& monitor_ids() const { return monitor_ids_; }
    std::string plan() const;
    /// The phases a step of stage s runs, in order (what step() runs and plan() prints).
    std::vector<StepPhase> step_phases(int s) const;
    const std::vector<std::string>& plugin_names(PluginKind k) const;
    std::size_t count(Kind k) const;
    std::size_t bytes() const;
    double damping() const { return damping_; }
    /// Rayleigh damping of stage s (off when the stage has none).
    RayleighDamping rayleigh(int s) const;
    /// Base motion of the current stage at time t. Without shaking: at rest, where the last
    /// shaking stage before it left the base (zero when none did).
    BaseMotion base_motion(double t) const;
    const GroundMotion* ground_motion() const { return motion_; }
    /// The ground motion of stage s (nullptr for a stage without shaking).
    const GroundMotion* stage_motion(int s) const;
    bool artificial_stress_on() const { return art_stress_; }
    bool regularisation_on() const { return regularise_; }
    /// Field that displacement is measured from: pos0 (initial position), or pos_ref when a
    /// stage sets reset_displacement (e.g. displacement since the end of the geostatic stage).
    FieldId displacement_reference() const { return f_ref_; }
    const std::vector<BodyInfo>& bodies() const { return bodies_; }
    /// Elastic moduli of the active model of material m.
    ElasticModuli elastic(int material) const;
    /// Name of the boundary that made particle i, or its material for soil.
    std::string group_name(std::size_t i) const;
    const std::vector<std::string>& boundary_plans() const { return boundary_plans_; }

  private:
    struct Ranks;                  ///< the run's ranks and this rank's ghosts (engine_ranks.cpp)
    std::unique_ptr<Ranks> dist_;  ///< null in one process
    void rebuild_distributed(bool migrate, bool count);
    bool needs_rebuild_distributed() const;
    void index_owned();
    void sync(std::initializer_list<FieldId> fields);
    void sync_before(StepPhase p);
    void sync_after(StepPhase p);
    double global_kinetic_energy() const;
    /// A health check across the ranks: when `bad` on any rank, the ranks that have it run
    /// `fail` (which throws), and every rank throws the first rank's error.
    template <class F>
    void fail_together(bool bad, F&& fail) const;
    void generate_particles();
    void setup_stabilisation();
    void collect_pair_modifiers();
    void init_stress_k0();
    void rebuild_neighbours();
    void compute_dt(double until);
    template <class Shape>
    void correction_matrices();
    template <class Shape, bool ArtificialStress, bool Morris, bool Corrected>
    void forces();
    template <class Shape, bool Morris, bool Xsph>
    void rates();
    template <class Shape>
    void second_order_stress();
    template <class Shape>
    void second_order_rates();
    std::vector<StepPhase> phases_for(bool viscous) const;
    void run_phase(StepPhase p, double until);
    std::string describe_phase(StepPhase p, int s) const;
    std::vector<StepPhase> phases_;  ///< of the current stage (begin_stage)
    void dispatch_correction();
    void dispatch_forces();
    void dispatch_rates();
    void compute_artificial_stress();
    void regularise_stress();
    void kick();
    void kick_rayleigh();
    void set_kick_maxima(double vmax2, double amax2);
    void add_viscous_stress();
    void restore_stress();
    void drift();
    void update_stress();
    void check_state();
    void boundary_phase(unsigned phase);
    std::pair<double, double> shear_column(int s) const;
    std::size_t index_lists_bytes() const;
    void check_rest(double fraction, double window);
    [[noreturn]] void report_nonfinite(const char* what, FieldId f) const;
    std::vector<float> pair_f_;  ///< F(r_ij) per listed pair, from pass 1 for pass 2

    Case case_;
    Registry& registry_;
    ParticleStore ps_;
    std::unique_ptr<NeighbourSearch> search_;
    double h_ = 0, c_max_ = 0;
    double t_ = 0, dt_ = 0, damping_ = 0;
    RayleighDamping ray_;            ///< of the current stage
    std::vector<double> ray_saved_;  ///< the soil's stored stress while the viscous part is added
    int stage_ = 0;
    RunStats stats_;
    double vmax_ = 0, amax_ = 0;

    // field handles
    FieldId f_ref_ = -1;
    /// The co-rotational stress rate the models returned in the last update (C : D_e), for
    /// Rayleigh's stiffness part on the elastic strain rate; only when a stage uses it.
    FieldId f_srate_ = -1;
    // optional fields: registered only when the scene uses them
    FieldId f_kc_ = -1;  ///< C^-1 per particle (momentum_correction only)
    FieldId f_art_ = -1, f_xsph_ = -1;
    // eq. 11's fields, from the boundaries' declared pair modifiers (collect_pair_modifiers)
    FieldId f_beta_ = -1, f_wdist_ = -1, f_normal_ = -1;
    std::vector<std::string> pair_modifier_boundaries_;  ///< "name (type)" of each declaring one
    bool art_stress_ = false, regularise_ = false;
    // second_order_correction: per particle the moments T (6), Q = V sigma T / 2 (8), the
    // effective stress S = sigma - R / V (4, not symmetric) and the first-order L (4)
    bool second_order_ = false;
    std::vector<double> so_T_, so_Q_, so_S_, so_L_;
    double as_n_ = 0, as_dr_ = 0;
    double as_kappa_ = 0;  ///< subtracted from f^n (artificial_stress_form = "consistent"), else 0
    std::vector<double> as_table_;  ///< artificial-stress factor f^n over r in [0, support]
    std::vector<double> reg_buf_;
    std::vector<std::shared_ptr<GroundMotion>> motions_;
    std::vector<std::unique_ptr<GroundMotion>> stage_sums_;  // per stage: several motions summed
    const GroundMotion* motion_ = nullptr;                   // of the current stage
    Vec held_disp_{};  // a stage without shaking after one with: the base stays where it ended
    std::vector<std::string> boundary_plans_;
    FieldId f_pos_, f_pos0_, f_vel_, f_acc_, f_rho_, f_drho_, f_mass_, f_stress_, f_velgrad_;

    struct MaterialModel {
        std::string model;
        std::shared_ptr<ConstitutiveModel> impl;
    };
    // [material][model name] and the active model of each material in this stage
    std::vector<std::vector<MaterialModel>> models_;
    std::vector<ConstitutiveModel*> active_;
    std::vector<std::vector<std::uint32_t>> material_index_;  // dynamic particles per material

    struct BoundaryInstance {
        std::string name, type;
        std::uint16_t group;
        std::shared_ptr<Boundary> impl;
        unsigned phases;
        std::vector<std::uint32_t> own;
    };
    std::vector<BoundaryInstance> boundaries_;
    std::vector<std::string> warnings_;
    void check_boundary_clearance();
    void check_body_thickness() const;
    DomainExitError domain_exit(std::size_t i) const;
    std::vector<std::uint32_t> monitor_index_;  // current index of each monitor_ids_ entry
    std::vector<std::uint32_t> monitor_ids_;
    std::vector<BodyInfo> bodies_;
    std::array<std::vector<std::string>, 3> plugin_names_;

    // run progress (checkpointed)
    double next_monitor_ = 0, next_snapshot_ = 0, next_checkpoint_ = 0, stage_start_ = 0;
    bool stage_done_ = false;               ///< the current stage ended early (stop_at_rest)
    double ke_peak_ = 0, rest_since_ = -1;  ///< stop_at_rest: stage peak, time KE fell below
    std::size_t rest_steps_ = 0;
    std::vector<StageReport> stage_reports_;
    long long rebuild_offset_ = 0;  ///< rebuilds counted before a resume, less the restoring ones
    double wall_before_ = 0;        ///< wall seconds of the sessions before a resume
    std::chrono::steady_clock::time_point run_wall0_{};  ///< when this session's run() began
    bool resumed_ = false;
};

}  // namespace seisph
