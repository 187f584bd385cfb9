// Shared helpers of the command line (see cli.hpp).
#include <omp.h>

#include <algorithm>

#include "cli.hpp"
#include "seisph/errors.hpp"

namespace seisph::cli {

std::vector<Command>& commands() {
    static std::vector<Command> list;
    return list;
}

Registrar::Registrar(Command c) {
    auto& list = commands();
    list.push_back(std::move(c));
    std::stable_sort(list.begin(), list.end(),
                     [](const Command& a, const Command& b) { return a.order < b.order; });
}

std::string usage() {
    std::string u = "usage: seisph <command> [options]\ncommands:\n";
    for (const auto& c : commands()) {
        std::size_t start = 0;
        while (start < c.usage.size()) {
            const auto end = c.usage.find('\n', start);
            u += "  " +
                 c.usage.substr(start, end == std::string::npos ? std::string::npos : end - start) +
                 "\n";
            if (end == std::string::npos) break;
            start = end + 1;
        }
    }
    u += "exit codes: 0 done, 1 other error, 2 bad input, 3 numerical failure, 130/143 interrupted "
         "(SIGINT/SIGTERM; --resume continues)\n";
    return u;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
    std::vector<Override> out;
    for (const auto& s : sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0)
            throw InputError("--set " + s +
                             ": expected KEY=VALUE, e.g. --set discretisation.spacing=0.02");
        out.push_back({s.substr(0, eq), s.substr(eq + 1)});
    }
    return out;
}

po::variables_map parse(const std::vector<std::string>& args, po::options_description& opts,
                        const po::positional_options_description& pos) {
    po::variables_map vm;
    try {
        po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
        po::notify(vm);
    } catch (const po::error& e) {
        throw InputError(std::string(e.what()) + "\n" + usage());
    }
    return vm;
}

void set_threads(int n) {
    if (n < 0)
        throw InputError("--threads " + std::to_string(n) + ": must be >= 1 (0 = all cores)");
    if (n > 0) omp_set_num_threads(n);
}

}  // namespace seisph::cli
