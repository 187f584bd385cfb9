// Shared pieces of the seisph command line. Each command lives in its own cmd_<name>.cpp and
// registers itself with SEISPH_COMMAND; main.cpp only dispatches (DESIGN.md section 4).
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "seisph/case.hpp"

namespace seisph {
class Engine;
}

namespace seisph::cli {

namespace po = boost::program_options;

using CommandFn = std::function<int(const std::vector<std::string>&)>;

struct Command {
    std::string name;
    std::string usage;  ///< one or more lines for the help text, without the leading "  "
    int order = 100;    ///< position in the help text
    CommandFn fn;
};

/// All registered commands, sorted by order.
std::vector<Command>& commands();
/// The help text built from the registered commands.
std::string usage();

struct Registrar {
    Registrar(Command c);
};

#define SEISPH_CLI_CONCAT2(a, b) a##b
#define SEISPH_CLI_CONCAT(a, b) SEISPH_CLI_CONCAT2(a, b)
/// SEISPH_COMMAND("name", order, "usage line", function)
#define SEISPH_COMMAND(name, order, usage_text, fn)          \
    static const ::seisph::cli::Registrar SEISPH_CLI_CONCAT( \
        seisph_cmd_, __LINE__)({name, usage_text, order, fn})

/// --set KEY=VALUE strings into overrides (InputError on a malformed one).
std::vector<Override> parse_overrides(const std::vector<std::string>& sets);

/// Parse with boost::program_options; errors become InputError with the usage text.
po::variables_map parse(const std::vector<std::string>& args, po::options_description& opts,
                        const po::positional_options_description& pos);

/// `seisph run --verify`: the run finished but its [verification] failed (or could not be
/// evaluated).
inline constexpr int kExitVerificationFailed = 4;

/// --threads N (0 = all cores; more than the hardware threads is capped with a warning).
void set_threads(int n);

/// InputError for an --out given as the empty string.
void check_out(const po::variables_map& vm);

/// The name of the lock file a run holds in its output directory.
inline constexpr const char* kRunLockFile = ".seisph.lock";

/// Take the advisory lock (flock) on DIR/.seisph.lock for the rest of the process's life, so
/// that two runs never write into one directory at once; the kernel releases it when the
/// process ends, a crash included. DIR must exist. The holder writes its PID and start time
/// into the file. InputError when another process holds it (naming that process) or the file
/// cannot be created (`what` names the option the directory came from, e.g. "--out").
void lock_run_dir(const std::string& what, const std::string& dir);

/// More planned steps than this is refused without --allow-long (issue 20 item 9).
inline constexpr double kMaxPlannedSteps = 1e9;
/// The planned step count and a wall-time estimate of a case, one line; refuses (InputError,
/// naming the keys that set the step) more than kMaxPlannedSteps unless allow_long.
std::string run_length(const Engine& e, bool allow_long);

/// What the process was doing, for the message when memory runs out (std::bad_alloc): e.g.
/// "building case X (about 1.2 GiB estimated)". main() names it.
void set_oom_context(std::string what);
const std::string& oom_context();

/// --max-memory SIZE of run and check: nullopt when not given.
std::optional<double> max_memory_option(const std::string& text);

}  // namespace seisph::cli
