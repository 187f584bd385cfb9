// seisph check (DESIGN.md section 4).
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

int cmd_check(const std::vector<std::string>& args) {
    Common c;
    po::options_description opts("check");
    opts.add_options()("case", po::value(&c.case_file)->required(), "case file")(
        "set", po::value(&c.sets)->composing(), "override")("plugin-path", po::value(&c.plugin_paths)->composing(),
                                                             "plugin directory");
    po::positional_options_description pos;
    pos.add("case", 1);
    parse(args, opts, pos);
    Registry registry;
    registry.set_search_path({c.plugin_paths.begin(), c.plugin_paths.end()});
    const Case cs = load_case(c.case_file, parse_overrides(c.sets), registry);
    for (const auto& w : cs.warnings) std::cerr << "seisph: warning: " << w << "\n";
    Engine engine(cs, registry);
    std::cout << cs.resolved_toml << "\n# step plan\n" << engine.plan();
    std::cout << "# case is valid\n";
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("check", 20, "check CASE.toml [--set KEY=VALUE]...   validate, print the resolved case and the step plan",
               cmd_check);
}  // namespace seisph::cli
