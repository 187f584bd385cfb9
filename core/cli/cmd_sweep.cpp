// seisph sweep (issue 5): a parametric study, cases run as child processes of this executable,
// or (issue 21 s. 2) submitted as one Slurm job array; seisph sweep-task runs one of its tasks.
#include <cstdlib>
#include <iostream>

#include "cli.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"
#include "seisph/sweep.hpp"

namespace seisph::cli {
namespace {

int cmd_sweep(const std::vector<std::string>& args) {
    SweepOptions o;
    std::string study, out, partition, time_limit, account;
    std::vector<std::string> sets;
    po::options_description opts("sweep");
    opts.add_options()("study", po::value(&study)->required(), "study file")(
        "out", po::value(&out), "output directory (default runs/<study name>[_quick])")(
        "quick", po::bool_switch(&o.quick), "apply the study's [quick] overrides")(
        "jobs", po::value(&o.jobs),
        "cases at a time (default: cores / threads; Slurm: the array's task limit, none by "
        "default)")("threads", po::value(&o.threads),
                    "threads per case (default 1; Slurm: --cpus-per-task)")(
        "set", po::value(&sets)->composing(), "override KEY=VALUE in every case")(
        "plugin-path", po::value(&o.plugin_paths)->composing(), "plugin directory")(
        "quiet", po::bool_switch(&o.quiet), "no progress")(
        "no-run", po::bool_switch(&o.no_run),
        "run nothing: tables, plots and report.md from the cases finished before")(
        "scheduler", po::value(&o.scheduler),
        "local (default: the cases run here) or slurm (one job array, submitted with sbatch)")(
        "partition", po::value(&partition), "Slurm partition (sbatch --partition)")(
        "time", po::value(&time_limit), "Slurm time limit per case (sbatch --time)")(
        "account", po::value(&account), "Slurm account (sbatch --account)")(
        "collect", po::bool_switch(&o.collect),
        "run and submit nothing: study.csv, plots and report.md from the cases on disk, "
        "with the status of each (pending / running in Slurm)");
    po::positional_options_description pos;
    pos.add("study", 1);
    const auto vm = parse(args, opts, pos);
    check_out(vm);
    if (vm.count("partition")) o.partition = partition;
    if (vm.count("time")) o.time_limit = time_limit;
    if (vm.count("account")) o.account = account;
    o.study_file = study;
    o.out = out;
    o.extra = parse_overrides(sets);
    Registry registry;
    registry.set_search_path({o.plugin_paths.begin(), o.plugin_paths.end()});
    for (const auto& w : registry.warnings()) std::cerr << "seisph: warning: " << w << "\n";
    return run_sweep(o, registry);
}

// One task of the job array `sweep --scheduler slurm` submits (its batch script runs this).
int cmd_sweep_task(const std::vector<std::string>& args) {
    std::string file;
    long index = -1;
    po::options_description opts("sweep-task");
    opts.add_options()("tasks", po::value(&file)->required(), "the array's tasks file")(
        "index", po::value(&index), "array index (default $SLURM_ARRAY_TASK_ID)");
    po::positional_options_description pos;
    pos.add("tasks", 1).add("index", 1);
    const auto vm = parse(args, opts, pos);
    if (!vm.count("index")) {
        const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
        if (!env) throw InputError("sweep-task: no INDEX and no SLURM_ARRAY_TASK_ID");
        index = std::strtol(env, nullptr, 10);
    }
    return run_sweep_task(file, index);
}

}  // namespace
SEISPH_COMMAND(
    "sweep", 50,
    "sweep STUDY.toml [--out DIR] [--quick] [--jobs N] [--threads N] [--set KEY=VALUE]...\n"
    "                 [--no-run] [--collect]\n"
    "                 [--scheduler local|slurm] [--partition P] [--time T] [--account A]\n"
    "                                      parametric study: cases side by side (or one Slurm job "
    "array), study.csv, plots, report.md",
    cmd_sweep);
SEISPH_COMMAND("sweep-task", 51,
               "sweep-task TASKS.toml [INDEX]   one task of a `sweep --scheduler slurm` job "
               "array (its batch script runs it)",
               cmd_sweep_task);
}  // namespace seisph::cli
