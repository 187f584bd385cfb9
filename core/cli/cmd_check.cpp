// seisph check (DESIGN.md section 4).
#include <omp.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "seisph/bench.hpp"
#include "seisph/case.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/memory.hpp"
#include "seisph/output.hpp"
#include "seisph/post.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph::cli {
namespace {
struct Common {
    std::vector<std::string> sets, plugin_paths;
    std::string case_file;
};

int cmd_check(const std::vector<std::string>& args) {
    Common c;
    bool allow_long = false;
    std::string max_memory;
    po::options_description opts("check");
    opts.add_options()("case", po::value(&c.case_file)->required(), "case file")(
        "set", po::value(&c.sets)->composing(), "override")(
        "plugin-path", po::value(&c.plugin_paths)->composing(), "plugin directory")(
        "allow-long", po::bool_switch(&allow_long), "accept a case that plans more than 1e9 steps")(
        "max-memory", po::value(&max_memory), "refuse a case estimated above SIZE (e.g. 4G)");
    po::positional_options_description pos;
    pos.add("case", 1);
    parse(args, opts, pos);
    Registry registry;
    registry.set_search_path({c.plugin_paths.begin(), c.plugin_paths.end()});
    const Case cs = load_case(c.case_file, parse_overrides(c.sets), registry);
    // after the case, which may send the check to the other dimension's core (and its plugins)
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    for (const auto& w : cs.warnings) std::cerr << "seisph: warning: " << w << "\n";
    // The particle count and memory from the lattice: a case that does not fit is refused
    // before a particle is allocated (the engine below builds them for the geometry checks).
    const std::string memory = check_memory(cs, max_memory_option(max_memory));
    set_oom_context("building case " + cs.name + " (estimated at " +
                    format_bytes(estimate_memory(cs).bytes) + ")");
    Engine engine(cs, registry);
    for (const auto& w : engine.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    const std::string length = run_length(engine, allow_long);
    std::cout << cs.resolved_toml << "\n# step plan\n"
              << engine.plan() << length << "\n# " << memory << "\n";
    // Limit equilibrium of a slope case: an independent factor of safety before running SPH.
    const SlopeLimitEquilibrium le = slope_limit_equilibrium(cs);
    std::cout << "# limit equilibrium (Bishop simplified, critical circle by grid search)\n";
    if (!le.applicable) {
        std::cout << "#   not applicable: " << le.reason << "\n";
    } else {
        char line[400];
        std::snprintf(line, sizeof line,
                      "#   body %s: H = %.4g m, angle %.4g deg, c = %.4g Pa, phi = %.4g deg, gamma "
                      "= %.5g N/m^3\n"
                      "#   FS static = %.4f\n#   critical circle: centre (%.4g, %.4g) m, radius "
                      "%.4g m, from x = %.4g "
                      "to %.4g m\n",
                      le.body.c_str(), le.height, le.angle_deg, le.section.c,
                      le.section.phi * 180 / 3.14159265358979, le.section.gamma, le.critical.fs,
                      le.critical.circle.xc, le.critical.circle.yc, le.critical.circle.R,
                      le.critical.x_entry, le.critical.x_exit);
        std::cout << line;
        if (le.pseudo && le.pseudo->ok())
            std::snprintf(line, sizeof line, "#   FS pseudo-static (k_h = %.4g) = %.4f\n", le.k_h,
                          le.pseudo->fs);
        else if (le.k_h > 0)
            std::snprintf(line, sizeof line, "#   FS pseudo-static (k_h = %.4g): no valid circle\n",
                          le.k_h);
        else
            std::snprintf(line, sizeof line,
                          "#   FS pseudo-static: skipped ([post] seismic_coefficient = 0)\n");
        std::cout << line;
        if (le.critical.fs > 1)
            std::snprintf(line, sizeof line, "#   k_y (FS = 1) = %.4f\n", le.k_y);
        else
            std::snprintf(line, sizeof line,
                          "#   k_y = 0: the slope does not stand under gravity (FS <= 1)\n");
        std::cout << line;
    }
    std::cout << "# case is valid\n";
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND(
    "check", 20,
    "check CASE.toml [--set KEY=VALUE]...   validate, print the resolved case and the step plan",
    cmd_check);
}  // namespace seisph::cli
