#include "seisph/bench.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "seisph/case.hpp"
#include "seisph/convergence.hpp"
#include "seisph/csv.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"
#include "seisph/json.hpp"
#include "seisph/output.hpp"
#include "seisph/particles.hpp"
#include "seisph/plot.hpp"
#include "seisph/registry.hpp"
#include "seisph/roofline.hpp"
#include "seisph/sweep.hpp"
#include "seisph/verify.hpp"

namespace fs = std::filesystem;

namespace seisph {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the whole process (all threads): next to the wall time it shows whether a run
// had its cores on a shared machine (cpu ~ wall x threads) or waited for them.
double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}
/// A spacing as a TOML float (the text --set takes).
std::string toml_real(double v) {
    std::string t = fmt("%.17g", v);
    if (t.find_first_of(".e") == std::string::npos) t += ".0";
    return t;
}
std::string num(double v) {
    return std::isfinite(v) ? fmt("%.6g", v) : std::string(std::isnan(v) ? "nan" : "inf");
}
Json jnum(double v) {
    return std::isfinite(v) ? Json(v) : Json(nullptr);
}

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return in ? a + " " + b + " " + c : std::string("unknown");
}

// ------------------------------------------------------------------------------- the CSV

// One table for every part; a part leaves the columns it has no value for empty.
const std::vector<std::string>& csv_columns() {
    static const std::vector<std::string> cols = [] {
        std::vector<std::string> c = {"section",
                                      "case",
                                      "model",
                                      "particles",
                                      "threads",
                                      "spacing_m",
                                      "steps",
                                      "sim_time_s",
                                      "wall_s",
                                      "cpu_s",
                                      "particle_steps_per_s",
                                      "per_core",
                                      "repeats",
                                      "particle_steps_per_s_min",
                                      "particle_steps_per_s_max",
                                      "spread",
                                      "core_ns_per_particle_step",
                                      "bytes_per_particle",
                                      "artificial_stress",
                                      "status",
                                      "value",
                                      "reference",
                                      "error",
                                      "tolerance",
                                      "within_tolerance",
                                      "pairs_per_particle",
                                      "flops_per_particle_step",
                                      "bytes_per_particle_step",
                                      "gflop_s",
                                      "fraction_of_peak_flops",
                                      "gbyte_s",
                                      "fraction_of_bandwidth"};
        for (const char* n : PhaseTimers::names) c.push_back(std::string(n) + "_s");
        return c;
    }();
    return cols;
}

struct CsvTable {
    std::vector<std::map<std::string, std::string>> rows;
    /// Every row under every column (a figure a slice does not measure is an empty field);
    /// the figures are formatted where they are measured (fmt), as bench.json has them.
    std::string text() const {
        csv::Writer w;
        const auto& cols = csv_columns();
        w.row(cols);
        for (const auto& r : rows) {
            for (const auto& c : cols) {
                const auto it = r.find(c);
                w.text(it == r.end() ? std::string_view() : std::string_view(it->second));
            }
            w.end();
        }
        return w.str();
    }
};

void put_timers(std::map<std::string, std::string>& row, Json& j, const PhaseTimers& t) {
    for (int k = 0; k < PhaseTimers::count; ++k) {
        row[std::string(PhaseTimers::names[k]) + "_s"] = fmt("%.4f", t.seconds[k]);
        j["timers_s"][PhaseTimers::names[k]] = t.seconds[k];
    }
}

// ------------------------------------------------------------------------- throughput

// The geostatic column of VERIFICATION.md A.1 (10 m high, E = 100 MPa, nu = 0.3, h = 1.2 dx)
// widened to reach the requested particle count, K0-initialised so that it is at rest while
// timed. Drucker-Prager: phi = 35 deg (the K0 state of nu = 0.3 is elastic for phi >~ 32 deg,
// VERIFICATION.md A.1 pitfall) with c = 10 kPa: a cohesive soil declares the tensile
// instability, so the artificial stress is on ("auto").
std::string column_case(const std::string& model, double dx, double width) {
    std::ostringstream os;
    os.precision(10);
    os << "[case]\nname = \"bench_column\"\n[discretisation]\nspacing = " << dx
       << "\nh_factor = 1.2\n[materials.soil]\nmodel = \"" << model
       << "\"\ndensity = 2000.0\nyoung_modulus = 1.0e8\npoisson_ratio = 0.3\n";
    if (model == "drucker_prager")
        os << "friction_angle = 35.0\ncohesion = 1.0e4\ndilatancy_angle = 0.0\nfit = "
              "\"plane_strain\"\n";
    os << "[bodies.column]\nmaterial = \"soil\"\nmin = [0.0, 0.0]\nmax = [" << width
       << ", 10.0]\n[boundaries.box]\ntype = \"rigid_wall\"\nslip = \"free_slip\"\n"
          "[initial]\nstress = \"k0\"\n[[stages]]\nduration = 1.0\ndamping = \"critical\"\n"
          "[output]\nparticles_csv = false\n";
    return os.str();
}

struct ThroughputResult {
    std::string model;
    double target = 0, particles = 0, dx = 0;
    int threads = 1, steps = 0;  ///< steps: all timed windows together
    /// wall, cpu: all windows together; pss: the median window's particle-steps/s
    double wall = 0, cpu = 0, pss = 0, sim_time = 0, setup_s = 0;
    std::vector<double> window_pss;   ///< each window's particle-steps/s, in order
    std::vector<int> window_steps;    ///< each window's steps
    double pss_min = 0, pss_max = 0;  ///< over the windows
    bool window_capped = false;       ///< a window stopped at the wall-time cap short of its steps
    std::size_t bpp = 0, rebuilds = 0;
    bool art_stress = false;
    double plastic_fraction = NAN;  ///< share of the soil with eps_p > 0 at the end (DP only)
    /// neighbour-list entries per dynamic particle, and the share inside the kernel's support
    /// (at the end of the timing): what the roofline's operation count needs
    double pairs_per_particle = 0, in_support_fraction = 1;
    bool gradient_correction = true;
    PhaseTimers timers;
};

// A spacing as cases and the CSV write it (ten significant digits).
std::string spacing_text(double dx) {
    return fmt("%.10g", dx);
}

// Time an engine built from c on `threads` threads (issue 22 section 2): a warm-up (at least 5
// steps and 0.5 s: caches, the lists paged in), then `w.repeats` timed windows one after
// another on the same engine, each running until it has lasted `w.seconds` of wall time AND
// taken `w.steps` steps, so that neither a small case (many short steps) nor a large one (few
// long steps) is timed over a blip. A window is cut at the cap (`w.cap_s`, reported as
// window_capped) on a machine so busy that its steps crawl, after at least `w.seconds`. The
// figure is the median window's particle-steps/s, with the fastest and slowest beside it.
// `after` sees the engine once timed (for figures of the final state).
ThroughputResult time_engine(const Case& c, int threads, const BenchWindow& w,
                             Registry& registry,
                             const std::function<void(const Engine&)>& after = {}) {
    omp_set_num_threads(threads);
    const auto t0 = Clock::now();
    Engine e(c, registry);
    e.begin_stage(0);
    {
        const auto tw = Clock::now();
        for (int k = 0; k < 5 || seconds_since(tw) < 0.5; ++k) e.step();
    }
    ThroughputResult r;
    r.setup_s = seconds_since(t0);
    const RunStats before = e.stats();
    const double t_before = e.time();
    r.particles = static_cast<double>(e.particles().size());
    for (int k = 0; k < w.repeats; ++k) {
        const auto t1 = Clock::now();
        const double c1 = process_cpu_s();
        int n = 0;
        double wall = 0;
        for (;;) {
            e.step();
            ++n;
            wall = seconds_since(t1);
            if (wall >= w.seconds && n >= w.steps) break;
            if (wall >= std::max(w.cap_s, w.seconds)) {
                r.window_capped = true;
                break;
            }
        }
        r.cpu += process_cpu_s() - c1;
        r.wall += wall;
        r.steps += n;
        r.window_steps.push_back(n);
        r.window_pss.push_back(r.particles * n / wall);
    }
    std::vector<double> sorted = r.window_pss;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t m = sorted.size();
    r.pss = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
    r.pss_min = sorted.front(), r.pss_max = sorted.back();
    r.threads = threads;
    r.bpp = e.bytes() / e.particles().size();
    r.art_stress = e.artificial_stress_on();
    r.sim_time = e.time() - t_before;
    r.rebuilds = e.stats().neighbour_rebuilds - before.neighbour_rebuilds;
    for (int k = 0; k < PhaseTimers::count; ++k)
        r.timers.seconds[k] = e.stats().timers.seconds[k] - before.timers.seconds[k];
    {
        const ParticleStore& ps = e.particles();
        const NeighbourList& nl = e.neighbours().list();
        const double* x[kDim];
        for (int d = 0; d < kDim; ++d) x[d] = ps.data(ps.require(field::pos), d);
        const double sup = 2.0 * e.smoothing_length(), sup2 = sup * sup;
        std::size_t dyn = 0, entries = 0, inside = 0;
        for (std::size_t i = 0; i + 1 < nl.offset.size() && i < ps.owned(); ++i) {
            if (!is_dynamic(ps.kind[i])) continue;
            ++dyn;
            for (const std::uint32_t j : nl.of(i)) {
                ++entries;
                double r2 = 0;
                for (int d = 0; d < kDim; ++d) r2 += (x[d][i] - x[d][j]) * (x[d][i] - x[d][j]);
                inside += r2 < sup2;
            }
        }
        r.pairs_per_particle = dyn ? static_cast<double>(entries) / static_cast<double>(dyn) : 0;
        r.in_support_fraction =
            entries ? static_cast<double>(inside) / static_cast<double>(entries) : 1;
        r.gradient_correction = c.gradient_correction;
    }
    if (after) after(e);
    return r;
}

ThroughputResult time_column(const std::string& model, double n_target, int threads,
                             const BenchWindow& w, Registry& registry) {
    // About 200 rows over the 10 m height at 10^4, 400 at 10^5, 1000 at 10^6; the width
    // makes up the count (at least 5 columns).
    const double dx = n_target <= 2e4 ? 0.05 : (n_target <= 2e5 ? 0.025 : 0.01);
    const double cols = std::max(5.0, std::round(n_target * dx / 10.0));
    const Case c = parse_case(column_case(model, dx, cols * dx), "bench_column.toml", {}, registry);
    ThroughputResult r = time_engine(c, threads, w, registry);
    r.model = model, r.target = n_target, r.dx = dx;
    return r;
}

// The Bui et al. (2008) collapse (configs/validation/bui2008_collapse.toml) at the spacing that
// gives n_target soil particles in its column (0.2 m x 0.1 m, read from the case), Drucker-Prager
// with the artificial stress switched on (the rods are cohesionless, so "auto" would leave it off),
// timed from the start of the collapse: the column's K0 state lies beyond the yield surface
// (VERIFICATION.md A.1), so every particle takes the plastic return from the first step. A window
// of a few hundred steps at 1e5 particles is about 1 ms of the collapse: the mass has barely
// started to move, so the neighbour lists are rarely rebuilt (`neighbour_rebuilds`); the accuracy
// slice's Bui runs give the figure over a whole collapse at fewer particles.
ThroughputResult time_collapse(const fs::path& configs, double n_target, int threads,
                               const BenchWindow& w, Registry& registry) {
    const fs::path config = configs / "validation/bui2008_collapse.toml";
    double area = 0;
    for (const BodyCase& b : load_case(config, {}, registry).bodies)
        area += std::abs(polygon_area(b.polygon));
    const double dx = std::sqrt(area / n_target);
    const Case c = load_case(config,
                             {{"discretisation.spacing", spacing_text(dx)},
                              {"stabilisation.artificial_stress", "\"on\""}},
                             registry);
    double plastic = 0;
    ThroughputResult r = time_engine(c, threads, w, registry, [&plastic](const Engine& e) {
        // share of the soil that has flowed plastically (eps_p > 0)
        const ParticleStore& ps = e.particles();
        const double* ep = ps.data(ps.require(field::eps_p));
        std::size_t soil = 0, n = 0;
        for (std::size_t i = 0; i < ps.size(); ++i)
            if (ps.kind[i] == Kind::soil) ++soil, n += ep[i] > 0;
        plastic = soil ? static_cast<double>(n) / static_cast<double>(soil) : 0.0;
    });
    r.model = "drucker_prager", r.target = n_target, r.dx = dx, r.plastic_fraction = plastic;
    return r;
}

// One throughput measurement as a CSV row and a bench.json object.
void throughput_row(const ThroughputResult& r, const std::string& case_name,
                    std::map<std::string, std::string>& row, Json& j) {
    const int t = r.threads;
    row["section"] = "throughput";
    row["case"] = case_name;
    row["model"] = r.model;
    row["particles"] = fmt("%.0f", r.particles);
    row["threads"] = std::to_string(t);
    row["spacing_m"] = spacing_text(r.dx);
    row["steps"] = std::to_string(r.steps);
    row["sim_time_s"] = num(r.sim_time);
    row["wall_s"] = fmt("%.4f", r.wall);
    row["cpu_s"] = fmt("%.4f", r.cpu);
    row["particle_steps_per_s"] = num(r.pss);
    row["particle_steps_per_cpu_s"] = num(r.particles * r.steps / r.cpu);
    row["per_core"] = num(r.pss / t);
    row["repeats"] = std::to_string(r.window_pss.size());
    row["particle_steps_per_s_min"] = num(r.pss_min);
    row["particle_steps_per_s_max"] = num(r.pss_max);
    row["spread"] = num((r.pss_max - r.pss_min) / r.pss);
    row["core_ns_per_particle_step"] = num(1e9 * t / r.pss);
    row["bytes_per_particle"] = std::to_string(r.bpp);
    row["artificial_stress"] = r.art_stress ? "on" : "off";
    row["status"] = "ok";
    j = Json::object();
    j["case"] = case_name;
    j["model"] = r.model;
    j["particles"] = r.particles;
    j["threads"] = t;
    j["spacing_m"] = r.dx;
    j["h_over_dx"] = 1.2;
    j["artificial_stress"] = r.art_stress;
    j["steps"] = r.steps;
    j["sim_time_s"] = r.sim_time;
    j["wall_s"] = r.wall;
    j["cpu_s"] = r.cpu;
    j["setup_and_warm_up_s"] = r.setup_s;
    j["particle_steps_per_s"] = r.pss;  // the median window's
    j["particle_steps_per_s_min"] = r.pss_min;
    j["particle_steps_per_s_max"] = r.pss_max;
    j["spread"] = (r.pss_max - r.pss_min) / r.pss;  // (max - min) / median
    {
        Json ws = Json::Array{};
        for (std::size_t k = 0; k < r.window_pss.size(); ++k) {
            Json wk = Json::object();
            wk["steps"] = r.window_steps[k];
            wk["particle_steps_per_s"] = r.window_pss[k];
            ws.push_back(wk);
        }
        j["windows"] = ws;
    }
    j["window_capped"] = r.window_capped;
    j["particle_steps_per_s_per_core"] = r.pss / t;
    // CPU time includes OpenMP spin-waiting: a fair figure on one thread only
    j["particle_steps_per_cpu_s"] = r.particles * r.steps / r.cpu;
    j["core_ns_per_particle_step"] = 1e9 * t / r.pss;
    j["bytes_per_particle"] = r.bpp;
    j["neighbour_rebuilds"] = r.rebuilds;
    if (std::isfinite(r.plastic_fraction)) j["plastic_fraction"] = r.plastic_fraction;
    put_timers(row, j, r.timers);
}

// --------------------------------------------------------------------------- accuracy

struct CaseRun {
    std::string status = "ok", diagnosis;
    double setup_s = 0, run_s = 0, cpu_s = 0;
    std::size_t particles = 0, soil = 0, bpp = 0;
    RunStats stats;
    Json summary;
    VerificationResult verification;
    int threads = 1;
    bool art_stress = false;
    std::string model;  ///< the materials' default models, joined with '+'
};

// The same path as `seisph run`: load the case with overrides, build the engine, run it
// under a RunWriter (monitors, final state, summary.json in dir), verify. Wall time = engine
// construction + run; the final files and the verification are not counted.
CaseRun run_case_in_process(const fs::path& config, const std::vector<Override>& overrides,
                            const fs::path& dir, Registry& registry) {
    const Case c = load_case(config, overrides, registry);
    CaseRun r;
    r.threads = omp_get_max_threads();
    for (const auto& m : c.materials)
        if (r.model.find(m.model) == std::string::npos)
            r.model.append(r.model.empty() ? "" : "+").append(m.model);
    const auto t0 = Clock::now();
    const double c0 = process_cpu_s();
    Engine e(c, registry);
    r.setup_s = seconds_since(t0);
    fs::create_directories(dir);
    RunWriter w(dir, false, true);
    const auto t1 = Clock::now();
    try {
        e.run(w);
    } catch (const NumericalError& ex) {
        r.status = "unstable";
        r.diagnosis = ex.what();
    }
    r.run_s = seconds_since(t1);
    r.cpu_s = process_cpu_s() - c0;
    r.summary = w.finish(e, r.status, r.diagnosis);
    r.verification = w.verification();
    r.stats = e.stats();
    r.particles = e.particles().size();
    r.soil = e.count(Kind::soil);
    r.bpp = e.bytes() / std::max<std::size_t>(1, e.particles().size());
    r.art_stress = e.artificial_stress_on();
    return r;
}

struct Measure {
    double value = NAN, reference = NAN, error = NAN;
};

double number_or_nan(const std::map<std::string, double>& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() ? NAN : it->second;
}

struct AccuracyCase {
    std::string key, config, error_text, value_text;
    std::vector<double> quick, full;  // spacings, coarse to fine
    std::vector<Override> fixed;      // applied to every resolution
    Measure (*measure)(const CaseRun&);
    /// The stated tolerance of the error at spacing dx (NaN where none is stated).
    double (*tolerance)(double dx) = [](double) -> double { return NAN; };
};

// Bui et al. (2008) run-out: VERIFICATION.md B.8 gives the experimental band 0.32 m (Lube 2005)
// to 0.38 m (Lajeunesse 2005). The reference is its middle, 0.35 m; the band's half width
// (8.6 %) is the uncertainty of that reference.
constexpr double kBuiRunoutLo = 0.32, kBuiRunoutHi = 0.38,
                 kBuiRunout = 0.5 * (kBuiRunoutLo + kBuiRunoutHi);

// The primary slip surface of the Bui collapse: the Coulomb active wedge, 45 + phi/2.
constexpr double kBuiSlip = 45.0 + 19.8 / 2;
// Nguyen, Bui & Fukagawa (2015): (d - d0)/d0 = 3.25 a^0.96 (0.65 < a < 1.5), 3.80 a^0.73
// (a > 1.5).
const double kRodsA1 = 3.25, kRodsA2 = 3.80 * std::pow(2.0, 0.73);

// (d - d0)/d0 of a rod column of width d0 = 0.1 m whose case measures from runout_origin = d0.
Measure rod_runout(const CaseRun& r, double reference) {
    Measure m;
    const Json* j = r.summary.find("deposit_tip_m");
    m.value = j ? j->number() / 0.1 : NAN;
    m.reference = reference;
    m.error = std::abs(m.value - reference) / reference;
    return m;
}

std::vector<Override> with(std::vector<Override> a, const std::vector<Override>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

const std::vector<AccuracyCase>& accuracy_cases() {
    // Snapshots off (the final state is still written), no particle CSV: the output phase
    // should not dominate the small runs.
    static const std::vector<Override> quiet = {{"output.snapshot_interval", "0.0"},
                                                {"output.particles_csv", "false"}};
    static const std::vector<AccuracyCase> cases = {
        {"geostatic",
         "verification/geostatic.toml",
         "largest of the sxx, syy, szz L2 errors over the interior against sigma_yy = -rho g (H - "
         "y), "
         "sigma_xx = sigma_zz = K0 sigma_yy (VERIFICATION.md A.1)",
         "largest component L2 error",
         // H/dx = 80, 100, 120 (coarser leaves no interior particle in the 1 m wide column)
         {0.125, 0.1, 1.0 / 12},
         {0.125, 0.1, 1.0 / 12, 0.0625, 0.05, 0.03125},
         quiet,
         [](const CaseRun& r) {
             Measure m;
             m.reference = 0;
             m.value = std::max({number_or_nan(r.verification.numbers, "sxx_l2_error"),
                                 number_or_nan(r.verification.numbers, "syy_l2_error"),
                                 number_or_nan(r.verification.numbers, "szz_l2_error")});
             for (const char* k : {"sxx_l2_error", "syy_l2_error", "szz_l2_error"})
                 if (!std::isfinite(number_or_nan(r.verification.numbers, k))) m.value = NAN;
             m.error = m.value;
             return m;
         },
         [](double) { return 0.02; }},  // VERIFICATION.md A.1: 2 % (L2 over the interior)
        {"shear_column",
         "verification/shear_column.toml",
         "|A - 1/cos(omega H/Vs)| / (1/cos(omega H/Vs)), A the surface/base velocity amplitude "
         "over "
         "t = 5-10 s at f1/2 (reference 1.4142, VERIFICATION.md A.3)",
         "surface/base amplitude ratio",
         {2.0, 1.0, 0.5},
         {2.0, 1.0, 0.5, 0.25},
         quiet,
         [](const CaseRun& r) {
             return Measure{number_or_nan(r.verification.numbers, "ratio"),
                            number_or_nan(r.verification.numbers, "reference"),
                            number_or_nan(r.verification.numbers, "relative_error")};
         }},
        {"bui_collapse",
         "validation/bui2008_collapse.toml",
         "|run-out - 0.35 m| / 0.35 m: 0.35 m is the middle of the experimental band 0.32 m (Lube "
         "2005) - 0.38 m (Lajeunesse 2005), VERIFICATION.md B.8; errors under 8.6 % lie inside the "
         "band",
         "run-out (m)",
         // 0.1 m x 0.2 m column: spacings that divide both
         {0.01, 1.0 / 150, 0.005},
         {0.01, 1.0 / 150, 0.005, 1.0 / 300, 0.0025, 0.002},
         quiet,
         [](const CaseRun& r) {
             Measure m;
             const Json* j = r.summary.find("runout_m");
             m.value = j ? j->number() : NAN;
             m.reference = kBuiRunout;
             m.error = std::abs(m.value - kBuiRunout) / kBuiRunout;
             return m;
         }},
        // The primary slip surface (issue 18): the line between moving (speed above 5 % of the
        // peak) and resting soil at t = 0.1 s, against the Coulomb active wedge 45 + phi/2 =
        // 54.9 deg, +-5 deg.
        {"bui_primary_slip",
         "validation/bui2008_collapse.toml",
         "|angle - 54.9 deg| / 54.9 deg, angle the primary slip surface at t = 0.1 s (moving: "
         "speed > 5 % of the peak, [post] primary_slip) against 45 + phi/2 (issue 18: +-5 deg)",
         "primary slip angle (deg)",
         {0.01, 0.005},
         {0.01, 0.005, 0.0025, 0.002},
         with(quiet, {{"stages[0].duration", "0.12"},
                      {"post.primary_slip", "{ time = 0.1, thresholds = [0.05] }"}}),
         [](const CaseRun& r) {
             Measure m;
             const Json* j = r.summary.find("primary_slip");
             const Json* a = j ? j->find("angle_deg") : nullptr;
             const Json* v = a ? a->find("0.05") : nullptr;
             m.value = v ? v->number() : NAN;
             m.reference = kBuiSlip;
             m.error = std::abs(m.value - kBuiSlip) / kBuiSlip;
             return m;
         },
         [](double) { return 5.0 / kBuiSlip; }},
        // True-2D aluminium rods, Nguyen, Bui & Fukagawa (2015, arXiv:1512.05180): maximum
        // run-out d from the wall, (d - d0)/d0 = 3.25 a^0.96 (0.65 < a < 1.5) and 3.80 a^0.73
        // (a > 1.5); here deposit_tip_m from runout_origin = d0, over d0 = 0.1 m; +-15 %.
        {"rods_a1",
         "validation/rod_collapse_a1.toml",
         "|(d - d0)/d0 - 3.25| / 3.25, d the far end of the deposit (deposit_tip_m), against "
         "Nguyen, Bui & Fukagawa (2015) 3.25 a^0.96 at a = 1 (issue 18: +-15 %)",
         "(d - d0)/d0",
         {0.01, 0.005},
         {0.01, 0.005, 0.0025},
         quiet,
         [](const CaseRun& r) { return rod_runout(r, kRodsA1); },
         [](double) { return 0.15; }},
        {"rods_a2",
         "validation/column_collapse_a2.toml",
         "|(d - d0)/d0 - 6.30| / 6.30, d the far end of the deposit (deposit_tip_m), against "
         "Nguyen, Bui & Fukagawa (2015) 3.80 a^0.73 at a = 2 (issue 18: +-15 %)",
         "(d - d0)/d0",
         {0.01, 0.005},
         {0.01, 0.005, 0.0025},
         quiet,
         [](const CaseRun& r) { return rod_runout(r, kRodsA2); },
         [](double) { return 0.15; }},
        {"oscillating_plate",
         "verification/oscillating_plate.toml",
         "|T - T_EB| / T_EB, T the period of the tip's vertical velocity, T_EB = 0.2541 s "
         "(Euler-Bernoulli, VERIFICATION.md A.5)",
         "period (s)",
         // H/dx = 4, 5, 6 (quick); up to 20 (VERIFICATION.md A.5's 3 % resolution: about 1200 s
         // on one thread with the second-order correction)
         {0.005, 0.004, 0.02 / 6},
         {0.005, 0.004, 0.02 / 6, 0.0025, 0.002, 0.001},
         quiet,
         [](const CaseRun& r) {
             return Measure{number_or_nan(r.verification.numbers, "period_s"),
                            number_or_nan(r.verification.numbers, "reference_s"),
                            number_or_nan(r.verification.numbers, "relative_error")};
         },
         // issue 3: 5 % at H/dx = 10, 3 % at H/dx >= 20 (H = 0.02 m); none stated coarser
         [](double dx) {
             const double h_dx = 0.02 / dx;
             return h_dx >= 20 - 1e-6 ? 0.03 : (h_dx >= 10 - 1e-6 ? 0.05 : NAN);
         }},
    };
    return cases;
}

// ------------------------------------------------------------------------------ helpers

fs::path find_configs(const fs::path& given) {
    auto ok = [](const fs::path& d) { return fs::exists(d / "verification" / "geostatic.toml"); };
    if (!given.empty()) {
        if (!ok(given))
            throw InputError(
                "--configs " + given.string() +
                ": not the shipped configs directory (no verification/geostatic.toml in it)");
        return given;
    }
    std::vector<fs::path> tries = {fs::current_path() / "configs"};
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        tries.push_back(exe.parent_path().parent_path().parent_path() /
                        "configs");  // build/bin/seisph
        tries.push_back(exe.parent_path().parent_path() / "share" / "seisph" / "configs");
    }
    for (const auto& d : tries)
        if (ok(d)) return d;
    std::string msg = "bench: cannot find the shipped configs directory (tried";
    for (const auto& d : tries) msg.append(" ").append(d.string());
    throw InputError(msg + "); pass --configs DIR (the repository's configs/)");
}

}  // namespace

const std::vector<std::string>& bench_parts() {
    static const std::vector<std::string> parts = [] {
        std::vector<std::string> p = {"throughput", "throughput:linear_elastic",
                                      "throughput:drucker_prager", "throughput:collapse",
                                      "accuracy"};
        for (const auto& c : accuracy_cases()) p.push_back("accuracy:" + c.key);
        p.push_back("roofline");
        p.push_back("tang");
        p.push_back("slope_convergence");
        return p;
    }();
    return parts;
}

ConvergenceOrder convergence_order(const std::vector<double>& spacing,
                                   const std::vector<double>& error) {
    ConvergenceOrder o;
    auto usable = [&](std::size_t k) {
        return k < error.size() && k < spacing.size() && std::isfinite(error[k]) && error[k] > 0 &&
               spacing[k] > 0;
    };
    const std::size_t n = std::min(spacing.size(), error.size());
    for (std::size_t k = 1; k < n; ++k)
        o.successive.push_back(usable(k - 1) && usable(k) && spacing[k] != spacing[k - 1]
                                   ? std::log(error[k - 1] / error[k]) /
                                         std::log(spacing[k - 1] / spacing[k])
                                   : NAN);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (std::size_t k = 0; k < n; ++k) {
        if (!usable(k)) continue;
        const double x = std::log(spacing[k]), y = std::log(error[k]);
        sx += x, sy += y, sxx += x * x, sxy += x * y, ++m;
    }
    const double den = m * sxx - sx * sx;
    o.fit = m >= 2 && den > 0 ? (m * sxy - sx * sy) / den : NAN;
    return o;
}

int run_bench(const BenchOptions& opt, Registry& registry) {
    const auto bench_t0 = Clock::now();
    // ---- what to run (all checks before anything runs)
    bool run_model[2] = {false, false};  // linear_elastic, drucker_prager
    bool run_collapse = false;
    std::vector<bool> run_acc(accuracy_cases().size(), false);
    bool run_tang = opt.tang, run_slope = false, run_roofline = false;
    if (opt.only.empty()) {
        run_model[0] = run_model[1] = run_collapse = run_roofline = true;
        run_acc.assign(run_acc.size(), true);
    }
    for (const auto& p : opt.only) {
        if (std::find(bench_parts().begin(), bench_parts().end(), p) == bench_parts().end()) {
            std::string valid;
            for (const auto& q : bench_parts()) valid.append(valid.empty() ? "" : ", ").append(q);
            throw InputError("--only " + p + ": not a part of the benchmark; valid: " + valid);
        }
        if (p == "throughput") run_model[0] = run_model[1] = run_collapse = true;
        if (p == "throughput:collapse") run_collapse = true;
        if (p == "throughput:linear_elastic") run_model[0] = true;
        if (p == "throughput:drucker_prager") run_model[1] = true;
        if (p == "accuracy") run_acc.assign(run_acc.size(), true);
        for (std::size_t k = 0; k < accuracy_cases().size(); ++k)
            if (p == "accuracy:" + accuracy_cases()[k].key) run_acc[k] = true;
        if (p == "tang") run_tang = true;
        if (p == "slope_convergence") run_slope = true;
        // the roofline reads the throughput slices: without them it times the 1e5 columns
        if (p == "roofline") run_roofline = true;
    }
    if (run_roofline && !run_model[0] && !run_model[1]) run_model[0] = run_model[1] = true;
    std::vector<int> threads = opt.threads;
    for (int t : threads)
        if (t < 1)
            throw InputError("--threads " + std::to_string(t) + ": thread counts must be >= 1");
    if (threads.empty()) {
        threads.push_back(1);
        if (omp_get_num_procs() > 1) threads.push_back(omp_get_num_procs());
    }
    std::sort(threads.begin(), threads.end());
    threads.erase(std::unique(threads.begin(), threads.end()), threads.end());
    for (double s : opt.spacings)
        if (!(s > 0) || !std::isfinite(s))
            throw InputError("--spacings " + num(s) + ": spacings must be positive (m)");
    BenchWindow window = opt.window;
    if (opt.quick) window.cap_s = std::min(window.cap_s, 30.0);
    if (window.repeats < 1)
        throw InputError("--repeats " + std::to_string(window.repeats) +
                         ": the number of timed windows must be >= 1");
    if (!(window.seconds > 0) || !std::isfinite(window.seconds))
        throw InputError("--window " + num(window.seconds) +
                         ": the shortest timed window must be positive (s)");
    if (window.steps < 1)
        throw InputError("--window-steps " + std::to_string(window.steps) + ": must be >= 1");
    for (double s : opt.sizes)
        if (!(s >= 100) || !(s <= 1e8))
            throw InputError("--sizes " + num(s) + ": particle counts must be in [100, 1e8]");
    if (opt.tang_threads < 0)
        throw InputError("--tang-threads " + std::to_string(opt.tang_threads) +
                         ": must be >= 1 (0 = all cores)");
    if (opt.accuracy_threads < 0)
        throw InputError("--accuracy-threads " + std::to_string(opt.accuracy_threads) +
                         ": must be >= 1 (0 = all cores)");
    std::vector<double> slope_h = opt.slope_spacings;
    if (slope_h.empty()) slope_h = {0.4, 0.2, 0.1, 0.05};
    if (slope_h.size() < 3)
        throw InputError("--slope-spacings: " + std::to_string(slope_h.size()) +
                         " given; the observed order needs at least 3, coarse to fine");
    for (std::size_t k = 0; k < slope_h.size(); ++k)
        if (!(slope_h[k] > 0) || !std::isfinite(slope_h[k]) ||
            (k && !(slope_h[k] < slope_h[k - 1])))
            throw InputError("--slope-spacings " + num(slope_h[k]) +
                             ": spacings must be positive and decrease (coarse to fine)");
    const bool any_case = run_tang || run_collapse || run_slope ||
                          std::find(run_acc.begin(), run_acc.end(), true) != run_acc.end();
    const fs::path configs = any_case ? find_configs(opt.configs) : fs::path();
    const int case_threads = opt.accuracy_threads > 0 ? opt.accuracy_threads : omp_get_num_procs();

    // the slope case: the study's own overrides at its first level, the spacing replaced
    std::vector<Override> slope_overrides;
    fs::path slope_base, slope_study;
    std::string slope_key;
    if (run_slope) {
        slope_study = configs / "studies" / "slope_angles_convergence.toml";
        const Study st = load_study(slope_study, true, opt.sets);
        if (!st.convergence)
            throw InputError(slope_study.string() + ": has no [convergence] table");
        slope_key = st.convergence->key;
        std::string names;
        for (const auto& c : st.cases) {
            if (c.level != 0) continue;
            names.append(names.empty() ? "" : ", ").append(c.base_name);
            if (c.base_name != opt.slope_case) continue;
            for (const auto& o : c.overrides)
                if (o.key != slope_key) slope_overrides.push_back(o);
        }
        if (slope_overrides.empty())
            throw InputError("--slope-case " + opt.slope_case + ": no such case in " +
                             slope_study.string() + "; valid: " + names);
        slope_base = st.base;
        for (double h : slope_h) {  // every level parses before anything runs
            auto o = slope_overrides;
            o.push_back({slope_key, toml_real(h)});
            load_case(slope_base, o, registry);
        }
    }

    fs::create_directories(opt.out);
    const std::string load0 = load_average();
    std::printf(
        "bench: %s, %d cores, load average at start %s (timings on a shared machine are noisy)\n",
        opt.quick ? "quick" : "full", omp_get_num_procs(), load0.c_str());
    double load1 = 0;
    std::sscanf(load0.c_str(), "%lf", &load1);
    const bool loaded = load1 > 0.5 * omp_get_num_procs();
    if (loaded)
        std::printf(
            "bench: warning: the machine is busy (load %.1f on %d cores): timings, multi-thread "
            "ones above "
            "all, measure the sharing as much as the code; cpu_s next to wall_s shows how much CPU "
            "each run got\n",
            load1, omp_get_num_procs());
    std::fflush(stdout);
    CsvTable csv;
    Json doc = Json::object();
    doc["quick"] = opt.quick;
    doc["cores"] = omp_get_num_procs();
    doc["load_average_start"] = load0;
    doc["machine_busy_at_start"] = loaded;
    {
        Json w = Json::object();
        w["repeats"] = window.repeats;
        w["min_seconds"] = window.seconds;
        w["min_steps"] = window.steps;
        w["cap_seconds"] = window.cap_s;
        doc["throughput_window"] = w;
    }
    std::vector<std::string> pngs;

    // ---- throughput and scaling
    const char* model_names[2] = {"linear_elastic", "drucker_prager"};
    // --only roofline without the throughput part: the roofline times the 1e5 columns alone
    const bool roofline_alone =
        run_roofline && !opt.only.empty() &&
        std::none_of(opt.only.begin(), opt.only.end(),
                     [](const std::string& p) { return p.rfind("throughput", 0) == 0; });
    const std::vector<double> sizes =
        !opt.sizes.empty() ? opt.sizes
        : roofline_alone   ? std::vector<double>{1e5}
        : opt.quick        ? std::vector<double>{1e4, 1e5}
                           : std::vector<double>{1e4, 1e5, 1e6};
    std::vector<ThroughputResult> tput;
    if (run_model[0] || run_model[1]) {
        Json rows = Json::Array{};
        for (int m = 0; m < 2; ++m) {
            if (!run_model[m]) continue;
            for (double n_target : sizes)
                for (int t : threads) {
                    const ThroughputResult r =
                        time_column(model_names[m], n_target, t, window, registry);
                    tput.push_back(r);
                    std::map<std::string, std::string> row;
                    Json j;
                    throughput_row(r, "geostatic_column", row, j);
                    csv.rows.push_back(row);
                    rows.push_back(j);
                    std::printf(
                        "bench: throughput %-14s %8.0f particles, %d thread(s): %6.3f M "
                        "particle-steps/s, median of %zu windows (%.3f-%.3f, spread %.0f %%; "
                        "%5.3f M per core; %5.3f M per CPU-second), %d steps in %.1f s, %zu "
                        "B/particle%s%s\n",
                        r.model.c_str(), r.particles, t, r.pss / 1e6, r.window_pss.size(),
                        r.pss_min / 1e6, r.pss_max / 1e6, 100 * (r.pss_max - r.pss_min) / r.pss,
                        r.pss / t / 1e6, r.particles * r.steps / r.cpu / 1e6, r.steps, r.wall,
                        r.bpp, r.art_stress ? ", artificial stress on" : "",
                        r.window_capped ? ", a window cut at the wall-time cap" : "");
                    std::fflush(stdout);
                }
        }
        doc["throughput"] = rows;

        // Plots: per-core throughput and core-time per particle-step against N; speed-up.
        std::vector<plot::Series> per_core, cost, speedup;
        Json scaling = Json::object();
        for (int m = 0; m < 2; ++m) {
            if (!run_model[m]) continue;
            Json sm = Json::object();
            for (int t : threads) {
                plot::Series a, b;
                a.label = b.label =
                    std::string(model_names[m]) + ", " + std::to_string(t) + " thread(s)";
                a.markers = b.markers = true;
                for (const auto& r : tput)
                    if (r.model == model_names[m] && r.threads == t) {
                        a.x.push_back(r.particles), a.y.push_back(r.pss / t / 1e6);
                        b.x.push_back(r.particles), b.y.push_back(1e9 * t / r.pss);
                    }
                if (b.y.size() >= 2) {
                    Json c = Json::object();
                    c["threads"] = t;
                    c["particles_smallest"] = b.x.front();
                    c["particles_largest"] = b.x.back();
                    c["core_ns_per_particle_step_smallest"] = b.y.front();
                    c["core_ns_per_particle_step_largest"] = b.y.back();
                    c["cost_ratio_largest_to_smallest"] = b.y.back() / b.y.front();
                    sm["cost_against_particles"].push_back(c);
                    std::printf(
                        "bench: scaling %-14s %d thread(s): cost per particle-step at %.0f "
                        "particles / at %.0f = %.3f\n",
                        model_names[m], t, b.x.back(), b.x.front(), b.y.back() / b.y.front());
                }
                per_core.push_back(a);
                cost.push_back(b);
            }
            // speed-up against threads, per size, relative to the fewest threads measured
            for (double n_target : sizes) {
                plot::Series s;
                s.markers = true;
                const ThroughputResult* base = nullptr;
                for (const auto& r : tput)
                    if (r.model == model_names[m] && r.target == n_target) {
                        if (!base) base = &r;
                        s.x.push_back(r.threads);
                        s.y.push_back(r.pss / base->pss * base->threads);
                        s.label = std::string(model_names[m]) + ", " + fmt("%.0f", r.particles) +
                                  " particles";
                        if (r.threads != base->threads) {
                            Json j = Json::object();
                            j["particles"] = r.particles;
                            j["threads"] = r.threads;
                            j["speed_up"] = r.pss / base->pss * base->threads;
                            j["parallel_efficiency"] =
                                r.pss / base->pss * base->threads / r.threads;
                            sm["speed_up_against_threads"].push_back(j);
                            std::printf(
                                "bench: scaling %-14s %8.0f particles: speed-up %.2f on %d threads "
                                "(efficiency %.0f %%)\n",
                                model_names[m], r.particles, r.pss / base->pss * base->threads,
                                r.threads, 100 * r.pss / base->pss * base->threads / r.threads);
                        }
                    }
                if (s.x.size() >= 2) speedup.push_back(s);
            }
            scaling[model_names[m]] = sm;
        }
        doc["scaling"] = scaling;
        plot::LineSpec ls;
        ls.title = "Throughput, geostatic column (K0 state), 2D, h = 1.2 dx";
        ls.x_label = "particles";
        ls.y_label = "M particle-steps/s per core";
        ls.log_x = true;
        plot::line_png((opt.out / "throughput.png").string(), per_core, ls);
        ls.title = "Cost per particle-step against N (flat = linear scaling)";
        ls.y_label = "core-ns per particle-step";
        ls.log_y = true;
        plot::line_png((opt.out / "scaling_particles.png").string(), cost, ls);
        pngs.insert(pngs.end(), {"throughput.png", "scaling_particles.png"});
        if (!speedup.empty()) {
            plot::Series ideal;
            ideal.label = "ideal";
            ideal.colour = {150, 150, 150};
            for (int t : threads) ideal.x.push_back(t), ideal.y.push_back(t);
            speedup.push_back(ideal);
            ls.title = "Speed-up against threads";
            ls.x_label = "threads";
            ls.y_label = "speed-up";
            ls.log_x = ls.log_y = false;
            plot::line_png((opt.out / "scaling_threads.png").string(), speedup, ls);
            pngs.push_back("scaling_threads.png");
        }
    }

    // ---- throughput on the collapse (issue 3: Drucker-Prager with artificial stress, >= 1e5
    // particles, 1 and all threads)
    if (run_collapse) {
        const std::vector<double> csizes =
            !opt.sizes.empty() ? opt.sizes : std::vector<double>{1e5};
        Json rows = Json::Array{};
        for (double n_target : csizes)
            for (int t : threads) {
                const ThroughputResult r = time_collapse(configs, n_target, t, window, registry);
                std::map<std::string, std::string> row;
                Json j;
                throughput_row(r, "bui2008_collapse", row, j);
                csv.rows.push_back(row);
                rows.push_back(j);
                std::printf(
                    "bench: throughput collapse (drucker_prager) %8.0f particles, %d thread(s): "
                    "%6.3f M particle-steps/s, median of %zu windows (spread %.0f %%; %5.3f M per "
                    "core), %zu B/particle, artificial "
                    "stress %s, %.0f %% of the soil plastic, %zu neighbour rebuilds in %d steps\n",
                    r.particles, t, r.pss / 1e6, r.window_pss.size(),
                    100 * (r.pss_max - r.pss_min) / r.pss, r.pss / t / 1e6, r.bpp,
                    r.art_stress ? "on" : "off", 100 * r.plastic_fraction, r.rebuilds, r.steps);
                std::fflush(stdout);
            }
        doc["throughput_collapse"] = rows;
    }

    // ---- the roofline (issue 22 section 1): this machine's ceilings, and what fraction of them
    // each throughput slice reaches, from the hand count of its operations and bytes
    if (run_roofline) {
        const int tmax = threads.back();
        std::printf("bench: roofline: measuring the floating-point peak and the triad bandwidth\n");
        std::fflush(stdout);
        omp_set_num_threads(1);
        const double peak = roofline::peak_flops();
        const double peak_scalar = roofline::peak_flops_scalar();
        // three arrays of 2^24 doubles (384 MiB in all): far beyond any cache
        const std::size_t n = std::size_t{1} << 24;
        const double bw1 = roofline::triad_bandwidth(n, 1);
        const double bwt = tmax > 1 ? roofline::triad_bandwidth(n, tmax) : bw1;
        Json rl = Json::object();
        rl["peak_flop_s_per_core"] = peak;
        rl["peak_flop_s_per_core_scalar"] = peak_scalar;
        rl["triad_byte_s_1_thread"] = bw1;
        rl["triad_byte_s_threads"] = bwt;
        rl["triad_threads"] = tmax;
        rl["ridge_flop_per_byte"] = peak / bw1;
        std::printf("bench: roofline: peak %.2f GFLOP/s per core (multiply-add chains at this "
                    "build's vector width; %.2f scalar); triad %.2f GB/s on 1 thread, %.2f GB/s "
                    "on %d; ridge at %.2f FLOP/B\n",
                    peak / 1e9, peak_scalar / 1e9, bw1 / 1e9, bwt / 1e9, tmax, peak / bw1);
        Json rows = Json::Array{};
        for (const ThroughputResult& r : tput) {
            roofline::StepConfig sc;
            sc.dimension = kDim;
            sc.artificial_stress = r.art_stress;
            sc.plastic = r.model == "drucker_prager";
            sc.gradient_correction = r.gradient_correction;
            sc.pairs_per_particle = r.pairs_per_particle;
            sc.in_support_fraction = r.in_support_fraction;
            const double fps = roofline::flops_per_particle_step(sc);
            const double bps = roofline::bytes_per_particle_step(sc);
            const double flop_s = fps * r.pss, byte_s = bps * r.pss;
            const double bw = r.threads > 1 ? bwt : bw1;
            const double ff = flop_s / (peak * r.threads), fb = byte_s / bw;
            const double ffs = flop_s / (peak_scalar * r.threads);
            std::map<std::string, std::string> row;
            row["section"] = "roofline";
            row["case"] = "geostatic_column";
            row["model"] = r.model;
            row["particles"] = fmt("%.0f", r.particles);
            row["threads"] = std::to_string(r.threads);
            row["particle_steps_per_s"] = num(r.pss);
            row["artificial_stress"] = r.art_stress ? "true" : "false";
            row["pairs_per_particle"] = fmt("%.2f", r.pairs_per_particle);
            row["flops_per_particle_step"] = fmt("%.0f", fps);
            row["bytes_per_particle_step"] = fmt("%.0f", bps);
            row["gflop_s"] = fmt("%.3f", flop_s / 1e9);
            row["fraction_of_peak_flops"] = fmt("%.3f", ff);
            row["gbyte_s"] = fmt("%.3f", byte_s / 1e9);
            row["fraction_of_bandwidth"] = fmt("%.3f", fb);
            csv.rows.push_back(row);
            Json j = Json::object();
            j["model"] = r.model;
            j["particles"] = r.particles;
            j["threads"] = r.threads;
            j["particle_steps_per_s"] = r.pss;
            j["pairs_per_particle"] = r.pairs_per_particle;
            j["in_support_fraction"] = r.in_support_fraction;
            j["flops_per_particle_step"] = fps;
            j["bytes_per_particle_step"] = bps;
            j["arithmetic_intensity_flop_per_byte"] = fps / bps;
            j["flop_s"] = flop_s;
            j["fraction_of_peak_flops"] = ff;
            j["fraction_of_scalar_peak_flops"] = ffs;
            j["byte_s"] = byte_s;
            j["fraction_of_bandwidth"] = fb;
            rows.push_back(j);
            std::printf("bench: roofline %-14s %8.0f particles, %d thread(s): %.0f FLOP and %.0f B "
                        "per particle-step (%.1f pairs), %.2f GFLOP/s = %.0f %% of peak (%.0f %% of "
                        "the scalar peak), %.2f GB/s = %.0f %% of the triad\n",
                        r.model.c_str(), r.particles, r.threads, fps, bps, r.pairs_per_particle,
                        flop_s / 1e9, 100 * ff, 100 * ffs, byte_s / 1e9, 100 * fb);
        }
        rl["slices"] = rows;
        Json counts = Json::Array{};
        for (const bool plastic : {false, true}) {
            roofline::StepConfig sc;
            sc.dimension = kDim, sc.plastic = plastic, sc.artificial_stress = plastic;
            Json c = Json::object();
            c["config"] = plastic ? "drucker_prager + artificial stress" : "linear_elastic";
            Json ts = Json::Array{};
            for (const auto& t : roofline::terms(sc)) {
                Json tj = Json::object();
                tj["term"] = t.name;
                tj["pass"] = t.where;
                tj["flops"] = t.flops;
                tj["per"] = t.per_pair ? "pair" : "particle";
                ts.push_back(tj);
            }
            c["terms"] = ts;
            counts.push_back(c);
        }
        rl["hand_count"] = counts;
        doc["roofline"] = rl;
        std::fflush(stdout);
    }

    // ---- accuracy against cost
    omp_set_num_threads(case_threads);
    Json acc = Json::object();
    std::vector<plot::Series> all_acc;
    std::vector<std::vector<double>> acc_dx;
    for (std::size_t ci = 0; ci < accuracy_cases().size(); ++ci) {
        if (!run_acc[ci]) continue;
        const AccuracyCase& ac = accuracy_cases()[ci];
        const std::vector<double>& dxs =
            !opt.spacings.empty() ? opt.spacings : (opt.quick ? ac.quick : ac.full);
        Json jc = Json::object();
        jc["config"] = "configs/" + ac.config;
        jc["error_measure"] = ac.error_text;
        jc["value"] = ac.value_text;
        jc["threads"] = case_threads;
        if (ac.key == "bui_collapse") {
            jc["reference_band_m"] = Json(Json::Array{kBuiRunoutLo, kBuiRunoutHi});
            jc["reference_m"] = kBuiRunout;
        }
        std::vector<double> errs, walls;
        plot::Series s;
        s.label = ac.key;
        s.markers = true;
        for (double dx : dxs) {
            std::vector<Override> ov = ac.fixed;
            ov.push_back({"discretisation.spacing", spacing_text(dx)});
            ov.insert(ov.end(), opt.sets.begin(), opt.sets.end());
            const fs::path dir = opt.out / "runs" / (ac.key + "_dx" + spacing_text(dx));
            const CaseRun r = run_case_in_process(configs / ac.config, ov, dir, registry);
            const Measure me = r.status == "ok" ? ac.measure(r) : Measure{};
            const double wall = r.setup_s + r.run_s;
            errs.push_back(me.error);
            walls.push_back(wall);
            s.x.push_back(wall);
            s.y.push_back(me.error);
            std::map<std::string, std::string> row;
            row["section"] = "accuracy";
            row["case"] = ac.key;
            row["model"] = r.model;
            row["particles"] = std::to_string(r.particles);
            row["threads"] = std::to_string(r.threads);
            row["spacing_m"] = spacing_text(dx);
            row["steps"] = std::to_string(r.stats.steps);
            row["sim_time_s"] = num(r.stats.sim_time);
            row["wall_s"] = fmt("%.4f", wall);
            row["cpu_s"] = fmt("%.4f", r.cpu_s);
            const double pss =
                r.run_s > 0 ? r.particles * static_cast<double>(r.stats.steps) / r.run_s : NAN;
            row["particle_steps_per_s"] = num(pss);
            row["per_core"] = num(pss / r.threads);
            row["core_ns_per_particle_step"] = num(1e9 * r.threads / pss);
            row["bytes_per_particle"] = std::to_string(r.bpp);
            row["artificial_stress"] = r.art_stress ? "on" : "off";
            row["status"] = r.status;
            row["value"] = num(me.value);
            row["reference"] = num(me.reference);
            row["error"] = num(me.error);
            const double tol = ac.tolerance(dx);
            const bool within = std::isfinite(tol) && std::abs(me.error) <= tol;
            if (std::isfinite(tol)) {
                row["tolerance"] = num(tol);
                row["within_tolerance"] = within ? "yes" : "no";
            }
            Json j = Json::object();
            j["spacing_m"] = dx;
            j["model"] = r.model;
            j["particles"] = r.particles;
            j["soil_particles"] = r.soil;
            j["steps"] = r.stats.steps;
            j["sim_time_s"] = r.stats.sim_time;
            j["wall_s"] = wall;
            j["cpu_s"] = r.cpu_s;
            j["setup_s"] = r.setup_s;
            j["run_s"] = r.run_s;
            j["particle_steps_per_s"] = jnum(pss);
            j["status"] = r.status;
            if (!r.diagnosis.empty()) j["diagnosis"] = r.diagnosis;
            j["value"] = jnum(me.value);
            j["reference"] = jnum(me.reference);
            j["error"] = jnum(me.error);
            if (std::isfinite(tol)) j["tolerance"] = tol, j["within_tolerance"] = within;
            if (ac.key == "bui_collapse") {
                j["inside_band"] = me.value >= kBuiRunoutLo && me.value <= kBuiRunoutHi;
                // the deposit fronts at fixed thicknesses, which unlike runout_m do not move
                // with the spacing (the case's [post] front_thickness)
                if (const Json* f = r.summary.find("front_at_thickness_m"))
                    j["front_at_thickness_m"] = *f;
            }
            if (ac.key == "geostatic") {
                for (const char* k : {"sxx_l2_error", "syy_l2_error", "szz_l2_error"})
                    j[k] = jnum(number_or_nan(r.verification.numbers, k));
                // next to the walls (5 %, VERIFICATION.md A.1): reported, not the measure
                for (const char* region : {"corner", "base", "side"})
                    for (const char* c : {"sxx", "syy", "szz"}) {
                        const std::string k = std::string(region) + "_" + c + "_l2_error";
                        j[k] = jnum(number_or_nan(r.verification.numbers, k));
                    }
            }
            j["run_dir"] = dir.string();
            put_timers(row, j, r.stats.timers);
            csv.rows.push_back(row);
            jc["runs"].push_back(j);
            std::printf(
                "bench: accuracy %-17s dx = %-10s %7zu particles, %7zu steps, %8.2f s: %s %s, "
                "error %s%s%s\n",
                ac.key.c_str(), spacing_text(dx).c_str(), r.particles, r.stats.steps, wall,
                ac.value_text.c_str(), num(me.value).c_str(), num(me.error).c_str(),
                std::isfinite(tol)
                    ? (std::string(within ? " (within " : " (OUTSIDE ") + num(100 * tol) + " %)")
                          .c_str()
                    : "",
                r.status == "ok" ? "" : (" (" + r.status + ")").c_str());
            std::fflush(stdout);
        }
        const ConvergenceOrder o = convergence_order(dxs, errs);
        Json succ = Json::Array{};
        for (double p : o.successive) succ.push_back(jnum(p));
        jc["order_successive"] = succ;
        jc["order_fit"] = jnum(o.fit);
        std::string succ_text;
        for (double p : o.successive)
            succ_text.append(succ_text.empty() ? "" : ", ").append(fmt("%.2f", p));
        std::printf(
            "bench: accuracy %-17s observed order (slope of log error against log dx): %s between "
            "successive "
            "spacings, %s least-squares\n",
            ac.key.c_str(), succ_text.c_str(), fmt("%.2f", o.fit).c_str());
        acc[ac.key] = jc;
        plot::LineSpec ls;
        ls.title = ac.key + ": error against wall time (" + std::to_string(case_threads) +
                   " thread(s)); order " + fmt("%.2f", o.fit);
        ls.x_label = "wall time (s)";
        ls.y_label = "relative error";
        ls.log_x = ls.log_y = true;
        plot::line_png((opt.out / ("accuracy_" + ac.key + ".png")).string(), {s}, ls);
        pngs.push_back("accuracy_" + ac.key + ".png");
        all_acc.push_back(s);
        acc_dx.push_back(dxs);
    }
    if (!all_acc.empty()) {
        doc["accuracy"] = acc;
        plot::LineSpec ls;
        ls.title = "Error against wall time, " + std::to_string(case_threads) + " thread(s)";
        ls.x_label = "wall time (s)";
        ls.y_label = "relative error";
        ls.log_x = ls.log_y = true;
        plot::line_png((opt.out / "accuracy.png").string(), all_acc, ls);
        pngs.push_back("accuracy.png");
        // The same errors against the spacing: the slope is the observed order.
        for (auto& series : all_acc) series.x = acc_dx[&series - all_acc.data()];
        ls.title = "Error against particle spacing (slope = observed order)";
        ls.x_label = "spacing dx (m)";
        plot::line_png((opt.out / "accuracy_order.png").string(), all_acc, ls);
        pngs.push_back("accuracy_order.png");
    }

    // ---- time to solution: the paper's first validation case at full resolution
    if (run_tang) {
        const fs::path dir = opt.out / "runs" / "tang_slope_pga";
        omp_set_num_threads(opt.tang_threads > 0 ? opt.tang_threads : omp_get_num_procs());
        const CaseRun r = run_case_in_process(configs / "validation" / "tang_slope_pga.toml",
                                              opt.sets, dir, registry);
        const double wall = r.setup_s + r.run_s;
        // The paper: 2.3 h for 4,167 particles x 10^6 steps on 8 threads.
        const double paper_s = 2.3 * 3600, paper_threads = 8;
        Json j = Json::object();
        j["config"] = "configs/validation/tang_slope_pga.toml";
        Json jo = Json::Array{};
        for (const auto& o : opt.sets) jo.push_back(std::string(o.key).append("=").append(o.value));
        j["overrides"] = jo;  // empty = the paper's full resolution and duration
        j["status"] = r.status;
        j["particles"] = r.particles;
        j["threads"] = r.threads;
        j["steps"] = r.stats.steps;
        j["sim_time_s"] = r.stats.sim_time;
        j["wall_s"] = wall;
        j["core_s"] = wall * r.threads;
        j["cpu_s"] = r.cpu_s;
        j["paper_wall_s"] = paper_s;
        j["paper_threads"] = paper_threads;
        j["paper_core_s"] = paper_s * paper_threads;
        j["speed_up_against_paper_wall"] = paper_s / wall;
        j["speed_up_against_paper_core_time"] = paper_s * paper_threads / (wall * r.threads);
        std::map<std::string, std::string> row;
        row["section"] = "time_to_solution";
        row["case"] = "tang_slope_pga";
        row["particles"] = std::to_string(r.particles);
        row["threads"] = std::to_string(r.threads);
        row["steps"] = std::to_string(r.stats.steps);
        row["sim_time_s"] = num(r.stats.sim_time);
        row["wall_s"] = fmt("%.4f", wall);
        row["cpu_s"] = fmt("%.4f", r.cpu_s);
        row["status"] = r.status;
        row["reference"] = num(paper_s);
        put_timers(row, j, r.stats.timers);
        csv.rows.push_back(row);
        doc["time_to_solution"] = j;
        std::printf(
            "bench: time to solution tang_slope_pga: %zu particles, %zu steps, %.1f s simulated in "
            "%.1f s on %d "
            "thread(s) (the paper: %.0f s on 8 threads)\n",
            r.particles, r.stats.steps, r.stats.sim_time, wall, r.threads, paper_s);
    }

    // ---- the slope study's headline metrics at four spacings (issue 18 section 3)
    if (run_slope) {
        omp_set_num_threads(case_threads);
        const std::vector<std::string> metric_paths = {"max_displacement_m", "influence_range_m",
                                                       "toe_runout_m",
                                                       "displacement_origin.final_displacement_m"};
        std::map<std::string, std::vector<double>> values;  // metric -> per level
        Json levels = Json::Array{};
        std::set<std::string> volume_keys;
        std::vector<Json> sums;
        for (double h : slope_h) {
            auto o = slope_overrides;
            o.push_back({slope_key, toml_real(h)});
            char name[64];
            std::snprintf(name, sizeof name, "slope_%s_dx%g", opt.slope_case.c_str(), h);
            const CaseRun r = run_case_in_process(slope_base, o, opt.out / "runs" / name, registry);
            const double wall = r.setup_s + r.run_s;
            sums.push_back(r.summary);
            if (const Json* v = r.summary.at("metrics.sliding_volume_m3"); v && v->members())
                for (const auto& [k, val] : *v->members()) volume_keys.insert(k);
            Json jl = Json::object();
            jl["spacing_m"] = h;
            jl["status"] = r.status;
            jl["particles"] = r.particles;
            jl["soil_particles"] = r.soil;
            jl["threads"] = r.threads;
            jl["steps"] = r.stats.steps;
            jl["sim_time_s"] = r.stats.sim_time;
            jl["wall_s"] = wall;
            jl["cpu_s"] = r.cpu_s;
            levels.push_back(jl);
            std::map<std::string, std::string> row;
            row["section"] = "slope_convergence";
            row["case"] = std::string(name);
            row["model"] = r.model;
            row["particles"] = std::to_string(r.particles);
            row["threads"] = std::to_string(r.threads);
            row["spacing_m"] = num(h);
            row["steps"] = std::to_string(r.stats.steps);
            row["sim_time_s"] = num(r.stats.sim_time);
            row["wall_s"] = fmt("%.4f", wall);
            row["cpu_s"] = fmt("%.4f", r.cpu_s);
            row["particle_steps_per_s"] =
                num(wall > 0 ? double(r.particles) * r.stats.steps / wall : NAN);
            row["status"] = r.status;
            put_timers(row, jl, r.stats.timers);
            csv.rows.push_back(row);
            std::printf(
                "bench: slope_convergence %s: dx = %g m, %zu particles, %zu steps, %.1f s "
                "on %d thread(s), %s\n",
                opt.slope_case.c_str(), h, r.particles, r.stats.steps, wall, r.threads,
                r.status.c_str());
            std::fflush(stdout);
        }
        std::vector<std::pair<std::string, std::string>> metrics;  // name, summary path
        for (const auto& m : metric_paths)
            metrics.push_back({m.substr(m.rfind('.') + 1), "metrics." + m});
        for (const auto& k : volume_keys) metrics.push_back({"sliding_volume_m3_" + k, k});
        Json est = Json::object();
        for (const auto& [m, path] : metrics) {
            std::vector<double> f;
            for (std::size_t k = 0; k < sums.size(); ++k) {
                const bool ok = *sums[k].get("status")->string() == "ok";
                double v = NAN;
                if (m.rfind("sliding_volume_m3_", 0) == 0) {
                    const Json* vs = sums[k].at("metrics.sliding_volume_m3");
                    const Json* x = vs ? vs->get(path) : nullptr;
                    v = x ? x->number() : NAN;
                } else
                    v = sums[k].number_at(path);
                f.push_back(ok ? v : NAN);
            }
            const ConvergenceEstimate e = estimate_convergence(slope_h, f);
            Json jm = Json::object();
            Json jv = Json::Array{};
            for (double v : f) jv.push_back(jnum(v));
            jm["values"] = jv;
            jm["order"] = jnum(e.order);
            jm["extrapolated"] = jnum(e.extrapolated);
            jm["error"] = jnum(e.error);
            jm["status"] = e.status;
            // the three coarsest levels too, where there are four or more: does p hold?
            if (f.size() >= 4) {
                const ConvergenceEstimate c = estimate_convergence(
                    {slope_h.begin(), slope_h.begin() + 3}, {f.begin(), f.begin() + 3});
                jm["order_coarsest_three"] = jnum(c.order);
                jm["status_coarsest_three"] = c.status;
            }
            est[m] = jm;
            std::map<std::string, std::string> row;
            row["section"] = "slope_convergence_estimate";
            row["case"] = m;
            row["spacing_m"] = num(slope_h.back());
            row["value"] = num(e.fine);
            row["reference"] = num(e.extrapolated);
            row["error"] = num(e.error);
            row["status"] = e.status;
            csv.rows.push_back(row);
            std::printf("bench: slope_convergence %s: order %s, Richardson %s, error %s (%s)\n",
                        m.c_str(), num(e.order).c_str(), num(e.extrapolated).c_str(),
                        num(e.error).c_str(), e.status.c_str());
        }
        Json j = Json::object();
        j["study"] = "configs/studies/slope_angles_convergence.toml";
        j["case"] = opt.slope_case;
        j["key"] = slope_key;
        j["levels"] = levels;
        j["estimates"] = est;
        j["method"] =
            "three finest levels: observed order, Richardson extrapolate, GCI (Fs 1.25); "
            "not converging (oscillatory, diverging, order outside 0.5-4): the largest change";
        doc["slope_convergence"] = j;
    }

    doc["peak_rss_bytes"] = peak_rss_bytes();
    doc["load_average_end"] = load_average();
    doc["wall_s"] = seconds_since(bench_t0);
    Json jp = Json::Array{};
    for (const auto& p : pngs) jp.push_back(p);
    doc["plots"] = jp;
    write_file_atomic(opt.out / "bench.csv", csv.text());
    write_file_atomic(opt.out / "bench.json", doc.dump() + "\n");
    std::string list;
    for (const auto& p : pngs) list.append(", ").append(p);
    std::printf("bench: %.1f s in all, load average at end %s; wrote %s/bench.csv, bench.json%s\n",
                seconds_since(bench_t0), load_average().c_str(), opt.out.string().c_str(),
                list.c_str());
    return 0;
}

}  // namespace seisph
