// seisph run (DESIGN.md section 4).
#include <omp.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "seisph/bench.hpp"
#include "seisph/case.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/output.hpp"
#include "seisph/registry.hpp"

namespace fs = std::filesystem;

namespace seisph::cli {
namespace {
struct Common {
    std::vector<std::string> sets, plugin_paths;
    std::string case_file;
};

int cmd_run(const std::vector<std::string>& args) {
    Common c;
    std::string out;
    int threads = 0;
    bool quiet = false, force = false;
    po::options_description opts("run");
    opts.add_options()("case", po::value(&c.case_file)->required(), "case file")(
        "out", po::value(&out), "output directory (default runs/<case name>)")(
        "set", po::value(&c.sets)->composing(), "override KEY=VALUE")("threads", po::value(&threads), "threads")(
        "plugin-path", po::value(&c.plugin_paths)->composing(), "plugin directory")("quiet", po::bool_switch(&quiet),
                                                                                    "no progress")(
        "force", po::bool_switch(&force), "overwrite an output directory that holds a finished run");
    po::positional_options_description pos;
    pos.add("case", 1);
    parse(args, opts, pos);
    set_threads(threads);

    Registry registry;
    registry.set_search_path({c.plugin_paths.begin(), c.plugin_paths.end()});
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    const Case cs = load_case(c.case_file, parse_overrides(c.sets), registry);
    for (const auto& w : cs.warnings) std::cerr << "seisph: warning: " << w << "\n";
    Engine engine(cs, registry);  // all validation happens before anything is written
    const fs::path dir = out.empty() ? fs::path("runs") / cs.name : fs::path(out);
    if (fs::exists(dir / "summary.json") && !force)
        throw InputError("--out " + dir.string() +
                         " already holds a finished run (summary.json); pass --force to overwrite it, or choose "
                         "another --out");
    try {
        fs::create_directories(dir);
        write_file_atomic(dir / ".seisph-write-test", "");
        fs::remove(dir / ".seisph-write-test");
    } catch (const std::exception& e) {
        throw InputError("--out " + dir.string() + ": cannot write there: " + e.what());
    }
    if (!quiet)
        std::cerr << "seisph: " << cs.name << ": " << engine.particles().size() << " particles, "
                  << omp_get_max_threads() << " threads, " << engine.end_time() << " s simulated -> " << dir.string()
                  << "\n";
    RunWriter writer(dir, isatty(STDERR_FILENO) != 0, quiet);
    try {
        engine.run(writer);
    } catch (const NumericalError& e) {
        writer.finish(engine, "unstable", e.what());
        std::cerr << "seisph: numerical failure: " << e.what() << "\n"
                  << "seisph: the last good state is in " << dir.string() << " (summary.json status \"unstable\")\n";
        return kExitNumerical;
    }
    const Json summary = writer.finish(engine, "ok", "");
    const RunStats& st = engine.stats();
    std::cout << "seisph: " << cs.name << " done: " << st.steps << " steps, " << st.sim_time << " s simulated in "
              << st.wall_s << " s wall, "
              << (st.wall_s > 0 ? engine.particles().size() * double(st.steps) / st.wall_s / 1e6 : 0.0)
              << " M particle-steps/s on " << omp_get_max_threads() << " threads\n";
    for (const auto& l : writer.verification().lines) std::cout << l << "\n";
    std::cout << "results: " << dir.string() << "/summary.json\n";
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("run", 10,
               "run CASE.toml [--out DIR] [--set KEY=VALUE]... [--threads N] [--plugin-path DIR]... [--quiet] [--force]",
               cmd_run);
}  // namespace seisph::cli
