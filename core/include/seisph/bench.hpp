// `seisph bench`: how fast the engine is, and what accuracy that time buys.
//  - throughput: particle-steps per second per core, bytes per particle and per-phase timers on
//    the geostatic column (linear elastic, and Drucker-Prager with artificial stress) at about
//    10^4, 10^5 and 10^6 particles on 1 and all threads;
//  - scaling (from the throughput runs): cost per particle-step against N, speed-up against
//    threads;
//  - accuracy against cost: four verification / validation cases at three or more spacings,
//    error against the closed form or the experiment versus wall time, with the observed
//    order of convergence;
//  - time to solution (--tang): the paper's first validation case at full resolution.
// Writes bench.csv, bench.json and PNG plots into the output directory.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "seisph/case.hpp"

namespace seisph {

class Registry;

/// How a throughput slice is timed (issue 22 section 2): `repeats` windows, each running until
/// it has lasted `seconds` of wall time and taken `steps` steps, cut at `cap_s` (after at least
/// `seconds`) on a machine too busy for that.
struct BenchWindow {
    int repeats = 3;
    double seconds = 2.0;
    int steps = 200;
    double cap_s = 120.0;
};

struct BenchOptions {
    bool quick = false;
    /// the throughput windows (--repeats, --window, --window-steps); --quick keeps them and
    /// times fewer sizes (1e4 and 1e5 particles), with a 30 s cap
    BenchWindow window;
    std::filesystem::path out = "bench";
    std::vector<int> threads;  ///< throughput thread counts; empty = 1 and all
    /// Parts to run: "throughput", "throughput:linear_elastic", "throughput:drucker_prager",
    /// "throughput:collapse" (the Bui collapse, DP + artificial stress, 1e5 particles or --sizes),
    /// "accuracy", "accuracy:<case>" (geostatic, shear_column, bui_collapse,
    /// oscillating_plate), "tang", "slope_convergence". Empty = throughput and accuracy (and
    /// tang with `tang`).
    std::vector<std::string> only;
    std::vector<double> spacings;  ///< replace the accuracy cases' spacings (empty = built in)
    std::vector<double> sizes;  ///< replace the throughput particle counts (empty = 1e4, 1e5, 1e6;
                                ///< --quick 1e4, 1e5)
    int accuracy_threads = 1;      ///< threads of the accuracy runs (0 = all)
    int tang_threads = 0;          ///< threads of the time-to-solution run (0 = all)
    bool tang = false;             ///< also run the time-to-solution case (about 20 min)
    /// Part "slope_convergence" (not in the default set, nor in --quick): one case of
    /// configs/studies/slope_angles_convergence.toml (its --quick settings) at the study's
    /// spacings and one finer (0.4, 0.2, 0.1, 0.05 m): observed order, Richardson extrapolate and
    /// GCI of the headline metrics from the three finest. About 1.5 h on one idle core.
    std::vector<double> slope_spacings;       ///< replace those spacings (coarse to fine, >= 3)
    std::string slope_case = "40deg_shaken";  ///< the study's case (without its level suffix)
    std::filesystem::path configs;            ///< the shipped configs/ directory (empty = found)
    std::vector<Override> sets;               ///< extra overrides for every accuracy and tang run
};

/// Names accepted by BenchOptions::only.
const std::vector<std::string>& bench_parts();

/// Slopes of log(error) against log(spacing) between successive resolutions (one fewer than
/// the points; NaN where an error is not positive and finite), and the least-squares slope
/// over all usable points (NaN with fewer than two).
struct ConvergenceOrder {
    std::vector<double> successive;
    double fit = 0;
};
ConvergenceOrder convergence_order(const std::vector<double>& spacing,
                                   const std::vector<double>& error);

/// Runs the selected parts; throws InputError for bad options (before anything runs).
int run_bench(const BenchOptions& opt, Registry& registry);

}  // namespace seisph
