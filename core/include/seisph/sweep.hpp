// Parametric studies (issue 5): `seisph sweep STUDY.toml` runs one base case over the product
// of parameter axes, each case a child process `seisph run ... --set KEY=VALUE`, up to a job
// budget at a time, resumable, and writes study.csv, the study plots and report.md.
//
// A study file:
//
//   [study]
//   name = "slope_angles"                     # default: the file's stem
//   description = "..."
//   base = "../slope/case_1-2.toml"           # relative to the study file
//   change = "what the study changes against the base, and why"   (free text, into report.md)
//   x_axis = "angle_deg"                      # plots: x (default: the first axis)
//   series_axis = "shaking"                   # plots: one line per level (default: the second)
//   [study.set]                               # overrides applied to every case
//   "materials.soil.cohesion" = 9500.0
//
//   [[axes]]                                  # values over one key ...
//   name = "angle_deg"                        # the study.csv column
//   key = "bodies.slope.angle"
//   values = [30.0, 40.0, 50.0, 60.0]
//   labels = ["30deg", "40deg", "50deg", "60deg"]   # optional, for the case names
//
//   [[axes]]                                  # ... or named sets of overrides
//   name = "shaking"
//   levels = [ { name = "false", label = "static", set = { "stages[1].ground_motion" = "" } },
//              { name = "true", label = "shaken", set = {} } ]
//
//   [quick]                                   # overrides applied with --quick
//   "discretisation.spacing" = 0.4
//
//   [[axes]]                                  # ... or a record suite (issue 17; README)
//   name = "record"                           # the study.csv column: the record's label
//   motion = "kobe"                           # the [ground_motions.NAME] entry it replaces
//   records = [ { label = "lomap", type = "record", file = "M.AT2", optional = true },
//               { label = "kt1", type = "synthetic", seed = 1, target_pga = 1.0,
//                 quick = { duration = 10.0 } } ]      # other keys: the plugin's own
//   folder = "DIR"                            # and/or: every *.AT2 / *.csv in DIR, by name
//   scale = { target = "spectrum", ec8 = { ag = 2.5, S = 1.2, TB = 0.15, TC = 0.5, TD = 2.0 },
//             periods = [0.1, 1.0], n_periods = 20, suite_floor = 0.9 }
//           # or { target = "pga", value = 2.5 }, { target = "sa", period = 0.5, value = 4.0 },
//           # periods = [lo, hi] in s or t1 = T1 (s) for ASCE 7-16's 0.2 T1 - 2.0 T1
//   fragility_im = "pga"                      # the IM of the fragility plots: pga | pgv | arias
//
//   [convergence]                             # every case at each level (issue 18 s. 3)
//   key = "discretisation.spacing"            # the key refined (overrides [quick]'s)
//   values = [0.4, 0.2, 0.1]                  # >= 3, coarse to fine; any ratios
//   safety_factor = 1.25                      # Roache's Fs of the GCI; labels = [...] optional
//
// With [convergence] the levels run as DIR/cases/<case>_dx<h>; study.csv has one row per case
// (the finest level) with <metric>_err, _order, _extrapolated, _convergence; convergence.csv,
// convergence_cost.csv, convergence.png and a report.md section hold the rest
// (seisph/convergence.hpp: the order, extrapolate and GCI).
//
// Each record replaces the whole entry ground_motions.<motion> (an inline-table override);
// paths are read from the study file's folder. Before anything runs the sweep builds each
// record through its plugin (so with the baseline correction the run applies), samples it
// over the shaking stage(s) as the run's input_motion is sampled, computes its 5 % spectrum
// and scale factor f, and sets the plugin's own PGA parameter (record: scale_to_pga,
// synthetic: target_pga) to f times the unscaled PGA: the run's input is f times the
// evaluated one, since the correction is linear.
//
// Case names join the axis labels with '_' (first axis first). Every key is checked: an
// unknown study key is an InputError naming the key path and the nearest valid key, and
// every case is parsed with its overrides before anything runs.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "seisph/case.hpp"

namespace seisph {

class Registry;

/// One record of a suite axis: its plugin and the plugin's parameters (TOML value texts).
struct SuiteRecord {
    std::string label, type;  ///< type: "record" or "synthetic"
    std::vector<std::pair<std::string, std::string>> params, quick_params;
};

/// How a suite is scaled. target: "none" (as given), "pga" (value m/s^2), "sa" (Sa(period) =
/// value m/s^2, 5 %) or "spectrum" (the EC8 spectrum ec8 over [t_lo, t_hi] on n_periods
/// log-spaced periods: each record's least-squares log factor, then one common factor >= 1
/// that lifts the suite mean to suite_floor times the target at every period; 0 = none).
struct SuiteScale {
    std::string target = "none";
    double value = 0, period = 0;
    double ec8_ag = 0, ec8_S = 1, ec8_TB = 0.15, ec8_TC = 0.4, ec8_TD = 2.0, ec8_eta = 1.0;
    /// a target spectrum given as (T s, Sa m/s^2) points instead of EC8: log-log between them
    std::vector<std::pair<double, double>> table;
    double t_lo = 0, t_hi = 0, t1 = 0;
    int n_periods = 20;
    double floor = 0.9;
};

struct SuiteAxis {
    std::string name, motion;
    std::vector<SuiteRecord> records;
    SuiteScale scale;
    std::string fragility_im = "pga";
    std::vector<std::string> skipped;  ///< optional records whose file is absent
};

/// The inline table that replaces ground_motions.<motion> for one record; scale_pga > 0 sets
/// the plugin's PGA parameter (scale_to_pga or target_pga).
std::string suite_record_table(const SuiteRecord& r, bool quick, double scale_pga);

struct StudyCase {
    std::string name;
    int suite_record = -1;           ///< index into Study::suite->records, -1 without a suite
    std::size_t suite_override = 0;  ///< the override holding the record's table
    std::vector<std::pair<std::string, std::string>> columns;  ///< axis name -> value text
    std::vector<std::string> labels;  ///< each axis's level label, in axis order
    std::vector<Override>
        overrides;          ///< in order: study.set, axes, quick, convergence, command line
    int level = -1;         ///< index into Study::convergence->values, -1 without [convergence]
    std::string base_name;  ///< the case without its level suffix (== name without levels)
};

/// A grid-convergence study ([convergence]): every case of the axes runs at each value of one
/// key (coarse to fine, e.g. the particle spacing), and the sweep writes the observed order,
/// the Richardson extrapolate and an error estimate of each headline metric.
struct Convergence {
    std::string key;                  ///< e.g. "discretisation.spacing"
    std::vector<double> values;       ///< strictly decreasing, > 0, at least 3
    std::vector<std::string> labels;  ///< the case-name suffixes ("dx0.4")
    double safety_factor = 1.25;      ///< Roache's GCI factor for three or more levels
};

struct Study {
    std::string name, description, change;
    std::filesystem::path file, base;  ///< base: absolute path of the base case
    std::vector<std::string> axis_names;
    std::vector<bool> axis_numeric;   ///< values axis (true) or levels axis (false)
    std::string x_axis, series_axis;  ///< series_axis "" when the study has one axis
    std::vector<StudyCase> cases;
    std::optional<SuiteAxis> suite;
    std::optional<Convergence> convergence;
    bool quick = false;
};

/// Read and check a study file. quick applies its [quick] overrides; extra are appended to
/// every case (the command line's --set). Throws InputError (exit 2).
Study load_study(const std::filesystem::path& file, bool quick, const std::vector<Override>& extra);

struct SweepOptions {
    std::filesystem::path study_file;
    std::filesystem::path out;  ///< empty: runs/<study name>, or runs/<study name>_quick
    bool quick = false;
    int jobs = 0;     ///< cases at a time; 0 = cores / threads
    int threads = 1;  ///< OpenMP threads per case
    bool quiet = false;
    /// Run nothing: write the tables, plots and report from the cases that finished before
    /// (the others are "not_run"), e.g. to look at a long study while it runs.
    bool no_run = false;
    std::vector<Override> extra;
    std::vector<std::string> plugin_paths;
    std::filesystem::path exe = "/proc/self/exe";  ///< the seisph executable the cases run with
    /// "local" (the cases run here, --jobs at a time) or "slurm": one Slurm job array of the
    /// unfinished cases is submitted with sbatch and run_sweep returns at once (issue 21 s. 2).
    std::string scheduler = "local";
    /// sbatch's --partition, --time and --account (only with scheduler "slurm").
    std::optional<std::string> partition, time_limit, account;
    /// Run and submit nothing: study.csv, the plots and report.md from the cases on disk, with
    /// the status of each (cases still queued in Slurm: pending / running).
    bool collect = false;
};

/// Validate every case (InputError before anything runs), run the cases that have no
/// finished result yet, then write DIR/study.csv, DIR/*.png and DIR/report.md.
/// Returns 0 when every case finished, 3 when some failed numerically (they are in the table
/// with their status), 1 when a case could not be run at all.
int run_sweep(const SweepOptions& opt, Registry& registry);

/// One task of a Slurm job array written by run_sweep with scheduler "slurm" (`seisph
/// sweep-task TASKS.toml INDEX`): runs case INDEX of the tasks file as the local scheduler runs
/// it (the same `seisph run` command line, output folder and log; resumed from its checkpoint
/// when it was interrupted), records its exit code and returns it. A case that finished
/// before is not run again.
int run_sweep_task(const std::filesystem::path& tasks_file, long index);

}  // namespace seisph
