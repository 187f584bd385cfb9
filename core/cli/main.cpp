// seisph command line: dispatches to the commands registered by cmd_*.cpp (DESIGN.md section 4).
#include <algorithm>
#include <iostream>

#include "cli.hpp"
#include "seisph/errors.hpp"
#include "seisph/params.hpp"
#include "seisph/plugin.hpp"

using namespace seisph;

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        std::cout << cli::usage();
        return args.empty() ? kExitBadInput : kExitOk;
    }
    const std::string cmd = args[0];
    args.erase(args.begin());
    try {
        if (cmd == "--version") {
            std::cout << "seisph 0.1.0 (plugin API " << kPluginApiVersion << ")\n";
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
    } catch (const InputError& e) {
        std::cerr << "seisph: error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const NumericalError& e) {
        std::cerr << "seisph: numerical failure: " << e.what() << "\n";
        return kExitNumerical;
    } catch (const std::exception& e) {
        std::cerr << "seisph: error: " << e.what() << "\n";
        return kExitOther;
    }
}
