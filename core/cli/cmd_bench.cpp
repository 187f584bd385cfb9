// seisph bench (DESIGN.md section 4).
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

int cmd_bench(const std::vector<std::string>& args) {
    BenchOptions b;
    std::string out = "bench";
    std::vector<int> threads;
    po::options_description opts("bench");
    opts.add_options()("quick", po::bool_switch(&b.quick), "few-minute version")("out", po::value(&out), "directory")(
        "threads", po::value(&threads)->multitoken(), "thread counts");
    po::positional_options_description pos;
    parse(args, opts, pos);
    b.out = out;
    b.threads = threads;
    Registry registry;
    registry.set_search_path({});
    return run_bench(b, registry);
}

}  // namespace
SEISPH_COMMAND("bench", 60, "bench [--quick] [--out DIR]            throughput benchmarks", cmd_bench);
}  // namespace seisph::cli
