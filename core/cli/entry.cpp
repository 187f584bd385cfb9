// seisph command line of one dimension: dispatches to the commands registered by cmd_*.cpp
// (DESIGN.md section 4). Built once per dimension into libseisph-cli.so (2D) and
// libseisph-cli-3d.so (3D), each against the core of its dimension; the seisph executable
// (front/seisph.cpp) loads the one a command needs and calls seisph_cli_main.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <new>

#include "cli.hpp"
#include "seisph/errors.hpp"
#include "seisph/memory.hpp"
#include "seisph/output.hpp"
#include "seisph/params.hpp"
#include "seisph/plugin.hpp"

using namespace seisph;

/// Runs the command line in argv. A command that meets a case of the other dimension (the core
/// throws DimensionError before anything is written) returns at once with *wanted set to that
/// dimension and its message in why (why_size bytes, NUL-terminated), printing nothing, when
/// `may_switch`: the executable runs the command again in that dimension. Otherwise (a process
/// restarted for the other dimension already) it is an input error like any other.
extern "C" __attribute__((visibility("default"))) int seisph_cli_main(int argc, char** argv,
                                                                      int may_switch, int* wanted,
                                                                      char* why,
                                                                      std::size_t why_size) {
    *wanted = 0;
    if (why_size) why[0] = '\0';
    // A file-size limit (ulimit -f) makes a write fail with EFBIG, reported with the file's
    // name, instead of killing the process with SIGXFSZ half way through a file.
    std::signal(SIGXFSZ, SIG_IGN);
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        std::cout << cli::usage();
        return args.empty() ? kExitBadInput : kExitOk;
    }
    const std::string cmd = args[0];
    args.erase(args.begin());
    try {
        if (cmd == "--version") {
            // What this build holds: the dimensions (-DSEISPH_BUILD_3D), MPI (-DSEISPH_MPI:
            // mpirun -np N seisph run) and -march=native (-DSEISPH_NATIVE).
            std::cout << "seisph 0.1.0 (plugin API " << kPluginApiVersion << "; "
                      << (SEISPH_HAS_3D ? "2D and 3D" : "2D only") << "; MPI "
                      << (SEISPH_HAS_MPI ? "yes" : "no") << "; -march=native "
                      << (SEISPH_HAS_NATIVE ? "yes" : "no") << ")\n";
            return kExitOk;
        }
        std::vector<std::string> names;
        for (const auto& c : cli::commands()) {
            if (c.name == cmd) {
                if (std::find(args.begin(), args.end(), "--help") != args.end() ||
                    std::find(args.begin(), args.end(), "-h") != args.end()) {
                    std::cout << cli::usage();
                    return kExitOk;
                }
                return c.fn(args);
            }
            names.push_back(c.name);
        }
        std::string msg = "unknown command '" + cmd + "'";
        if (auto near = nearest_name(cmd, names); !near.empty())
            msg += " (did you mean '" + near + "'?)";
        throw InputError(msg + "\n" + cli::usage());
    } catch (const DimensionError& e) {
        if (may_switch) {
            *wanted = e.wanted();
            if (why_size) std::snprintf(why, why_size, "%s", e.what());
            return kExitBadInput;
        }
        std::cerr << "seisph: error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const InputError& e) {
        std::cerr << "seisph: error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const NumericalError& e) {
        std::cerr << "seisph: numerical failure: " << e.what() << "\n";
        return kExitNumerical;
    } catch (const std::bad_alloc&) {
        // Out of memory anywhere: say so, and what was being done, not a bare "std::bad_alloc".
        const std::string& what = cli::oom_context();
        std::cerr << "seisph: error: out of memory (std::bad_alloc) in seisph " << cmd
                  << (what.empty() ? std::string() : " while " + what)
                  << ": the process could not get more memory (peak resident "
                  << format_bytes(static_cast<double>(peak_rss_bytes())) << "; now available "
                  << format_bytes(available_memory().bytes) << ", " << available_memory().source
                  << "); reduce the case (a larger discretisation.spacing) or free memory\n";
        return kExitOther;
    } catch (const std::exception& e) {
        std::cerr << "seisph: error: " << e.what() << "\n";
        return kExitOther;
    }
}
