// seisph bench (DESIGN.md section 4).
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "seisph/bench.hpp"
#include "seisph/registry.hpp"

namespace seisph::cli {
namespace {

int cmd_bench(const std::vector<std::string>& args) {
    BenchOptions b;
    std::string out = "bench", configs;
    std::vector<std::string> sets, plugin_paths;
    po::options_description opts("bench");
    opts.add_options()("quick", po::bool_switch(&b.quick), "few-minute version")(
        "out", po::value(&out), "output directory (default bench)")(
        "threads", po::value(&b.threads)->multitoken(),
        "throughput thread counts (default 1 and all)")(
        "only", po::value(&b.only)->multitoken(),
        "parts: throughput[:linear_elastic|:drucker_prager|:collapse], accuracy[:CASE], tang, "
        "slope_convergence")("spacings", po::value(&b.spacings)->multitoken(),
                             "spacings (m) for the accuracy cases")(
        "sizes", po::value(&b.sizes)->multitoken(),
        "particle counts for the throughput runs (default 1e4 1e5 1e6; --quick 1e4 1e5)")(
        "repeats", po::value(&b.window.repeats),
        "timed windows per throughput slice (default 3; the median is reported)")(
        "window", po::value(&b.window.seconds),
        "shortest wall time of a timed window, s (default 2)")(
        "window-steps", po::value(&b.window.steps),
        "fewest steps of a timed window (default 200)")(
        "accuracy-threads", po::value(&b.accuracy_threads),
        "threads of the accuracy runs (default 1; 0 = all)")(
        "tang-threads", po::value(&b.tang_threads), "threads of the tang run (default 0 = all)")(
        "tang", po::bool_switch(&b.tang),
        "also the time to solution of configs/validation/tang_slope_pga.toml")(
        "slope-spacings", po::value(&b.slope_spacings)->multitoken(),
        "spacings (m) of --only slope_convergence, coarse to fine (default 0.4 0.2 0.1 0.05)")(
        "slope-case", po::value(&b.slope_case),
        "the slope_angles_convergence case of --only slope_convergence (default 40deg_shaken)")(
        "configs", po::value(&configs), "the shipped configs/ directory")(
        "set", po::value(&sets)->composing(), "override KEY=VALUE in every accuracy and tang run")(
        "plugin-path", po::value(&plugin_paths)->composing(), "plugin directory");
    po::positional_options_description pos;
    check_out(parse(args, opts, pos));
    b.out = out;
    b.configs = configs;
    b.sets = parse_overrides(sets);
    Registry registry;
    registry.set_search_path({plugin_paths.begin(), plugin_paths.end()});
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    return run_bench(b, registry);
}

}  // namespace
SEISPH_COMMAND(
    "bench", 60,
    "bench [--quick] [--out DIR] [--only PART]... [--threads N...] [--tang]\n"
    "                                         throughput, scaling, accuracy against cost",
    cmd_bench);
}  // namespace seisph::cli
