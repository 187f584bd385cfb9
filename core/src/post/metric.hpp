// The metrics of post_process (seisph/post.hpp), one per file in this folder, each declared by
// its name, what it writes into summary.json's `metrics`, what it reads, its compute(), and
// its lines in report.md (rows of the metrics table and/or a section of its own).
// They run in the order of the list in metrics.cpp (one line each), which is the order of the
// keys in summary.json. Adding a metric: a new file here defining `const Metric my_metric`,
// its declaration below, and its line in metrics.cpp (and core/CMakeLists.txt picks up the
// file). Internal to the core: not part of the installed SDK.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "seisph/intensity.hpp"
#include "seisph/json.hpp"
#include "seisph/motion.hpp"
#include "seisph/post.hpp"

namespace seisph {
struct Case;
}

namespace seisph::post {

/// What every metric may read: the run's state, monitors and the slope's limit equilibrium.
struct Inputs {
    const Case& c;
    const PostParticles& p;
    const std::vector<MonitorSeries>& monitors;
    const MonitorSeries& base;
    const SlopeLimitEquilibrium& le;
    const MonitorSeries& sliding;       ///< the sliding mass's monitor (empty when none)
    const motion::InputMotion* input;  ///< input_motion.csv (nullptr for older runs)
    bool shaken;                        ///< some stage shakes the base
};

/// What a metric computes for the ones after it (each field says which metric sets it).
struct Shared {
    // input_motion
    motion::InputMotion in_from_base;          ///< the input rebuilt from the base monitor
    const motion::InputMotion* in = nullptr;  ///< the input motion used, or nullptr
    double pga_in = 0;                         ///< its horizontal PGA, m/s^2
    motion::IntensityMeasures im_in;           ///< its intensity measures
    std::vector<double> periods;               ///< the periods of every spectrum
    // slip_surface
    std::size_t n_moved = 0;                   ///< soil particles moved beyond slip_threshold
    double umax_moved = 0, usum_moved = 0;     ///< their largest and summed displacement, m
};

struct Metric {
    const char* name;
    const char* writes;  ///< the keys it adds to summary.json's metrics
    const char* needs;   ///< what it reads (files, and the metrics before it)
    void (*compute)(const Inputs&, Shared&, PostResult&);
    /// its rows of report.md's metrics table ("| name | value |"), or nullptr
    void (*table_rows)(std::ostream&, const Case&, const PostResult&) = nullptr;
    /// its own section of report.md, after the table, or nullptr
    void (*section)(std::ostream&, const Case&, const PostResult&) = nullptr;
};

/// The metrics in the order they run (metrics.cpp).
const std::vector<Metric>& metrics();

extern const Metric input_motion, monitor_motion, slip_surface, toe_runout, limit_equilibrium;

// ---- shared helpers (common.cpp)
/// A figure for report.md ("n/a" when not finite).
std::string fmt(double v, const char* f = "%.4g");
/// The number under `key` (searched depth-first), NaN when absent.
double metric(const Json& m, const std::string& key);
Json num(double v);  ///< the number, or null when not finite
/// Periods of the reported spectra: 0 (the PGA), then 40 from 0.05 to 5 s, evenly in log T.
std::vector<double> spectrum_periods();
Json spectrum_json(const std::vector<double>& periods, const std::vector<double>& sa);
/// Intensity measures into a table; t0 places the Husid times in case time.
void put_intensity(Json& j, const motion::IntensityMeasures& im, double t0);
/// Slowest shear-wave speed of the case's materials, m/s (+inf where none has moduli).
double slowest_vs(const Case& c);
/// Ten spacings a shear wavelength: the highest frequency the lattice carries, Hz.
double resolved_frequency_hz(const Case& c);
/// The cut-off of monitor accelerations: the lower of [post] pga_lowpass_hz and Vs / (10 dx).
double monitor_lowpass_hz(const Case& c);

}  // namespace seisph::post
