// Shared helpers of the command line (see cli.hpp).
#include <fcntl.h>
#include <omp.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/memory.hpp"

namespace seisph::cli {

namespace {
std::string& oom_context_ref() {
    static std::string s;
    return s;
}
}  // namespace

void set_oom_context(std::string what) {
    oom_context_ref() = std::move(what);
}
const std::string& oom_context() {
    return oom_context_ref();
}

std::optional<double> max_memory_option(const std::string& text) {
    if (text.empty()) return std::nullopt;
    return parse_memory_size(text, "--max-memory");
}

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
    u += "exit codes: 0 done, 1 other error, 2 bad input, 3 numerical failure, 4 verification "
         "failed (run --verify), 130/143 interrupted (SIGINT/SIGTERM; --resume continues)\n";
    return u;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
    std::vector<Override> out;
    for (const auto& s : sets) {
        // One --set is one line: a newline would silently drop the rest of the value.
        for (std::size_t k = 0; k < s.size(); ++k) {
            const auto ch = static_cast<unsigned char>(s[k]);
            if (ch >= 0x20 && ch != 0x7f) continue;
            std::string shown;
            for (const unsigned char x : s) {
                char esc[8];
                if (x == '\n')
                    shown += "\\n";
                else if (x == '\t')
                    shown += "\\t";
                else if (x == '\r')
                    shown += "\\r";
                else if (x < 0x20 || x == 0x7f)
                    std::snprintf(esc, sizeof esc, "\\x%02x", x), shown += esc;
                else
                    shown += char(x);
            }
            char code[8];
            std::snprintf(code, sizeof code, "0x%02x", ch);
            throw InputError("--set " + shown + ": a control character (byte " + code +
                             " at position " + std::to_string(k) +
                             ") in KEY=VALUE; a --set value is one line of printable text (write "
                             "a newline inside a TOML string as \\n)");
        }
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
    // More threads than the machine runs at once only wait on each other (999 ran 1000 times
    // slower): capped, with a warning.
    const int hw = std::max(1, omp_get_num_procs());
    if (n > hw) {
        std::cerr << "seisph: warning: --threads " << n << " is more than the " << hw
                  << " hardware threads of this machine; using " << hw << "\n";
        n = hw;
    }
    if (n > 0) omp_set_num_threads(n);
}

void check_out(const po::variables_map& vm) {
    if (vm.count("out") && vm["out"].as<std::string>().empty())
        throw InputError(
            "--out \"\": an empty directory name; give a directory, or leave --out out for the "
            "default");
}

void lock_run_dir(const std::string& what, const std::string& dir) {
    const std::string path = dir + "/" + kRunLockFile;
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        throw InputError(what + " " + dir + ": cannot write there: cannot create the lock file " +
                         path + ": " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        if (err != EWOULDBLOCK) {
            ::close(fd);
            throw InputError(what + " " + dir + ": cannot lock " + path + ": " +
                             std::strerror(err));
        }
        // Held: the holder writes its PID and start time just after taking the lock.
        std::string holder;
        for (int k = 0; k < 50 && holder.empty(); ++k) {
            char buf[256];
            const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
            if (n > 0) holder.assign(buf, std::size_t(n));
            if (holder.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        ::close(fd);
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' '))
            holder.pop_back();
        for (std::size_t at; (at = holder.find('\n')) != std::string::npos;)
            holder.replace(at, 1, ", ");
        throw InputError(what + " " + dir + " is in use by another seisph run (" +
                         (holder.empty() ? std::string("process unknown") : holder) +
                         "; lock file " + path +
                         "); wait for it to end, or choose another directory");
    }
    // Ours until the process ends (the descriptor is never closed).
    const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm utc{};
    gmtime_r(&now, &utc);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
    const std::string text = "PID " + std::to_string(::getpid()) + "\nstarted " + when + "\n";
    // The lock is held even where its description cannot be written.
    if (::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, text.data(), text.size(), 0);
}

std::string run_length(const Engine& e, bool allow_long) {
    const double steps = e.planned_steps();
    // A rough rate: seisph bench's Drucker-Prager figure on an idle core (2.4 M particle-steps/s
    // at 1e5 particles), rounded down; a loaded or slower machine takes longer.
    constexpr double kRatePerThread = 2e6;
    const double wall = steps * static_cast<double>(e.particles().size()) /
                        (kRatePerThread * std::max(1, omp_get_max_threads()));
    std::ostringstream os;
    os.precision(3);
    os << "planned: at least " << steps << " steps (each stage's duration over its largest step), "
       << "about ";
    if (wall < 120)
        os << wall << " s";
    else if (wall < 7200)
        os << wall / 60 << " min";
    else if (wall < 2 * 86400)
        os << wall / 3600 << " h";
    else
        os << wall / 86400 << " days";
    os << " of wall time at 2 M particle-steps/s per thread on " << omp_get_max_threads()
       << " threads";
    if (!(steps <= kMaxPlannedSteps) && !allow_long)
        throw InputError("the run needs at least " + os.str().substr(os.str().find("least ") + 6) +
                         "; more than 1e9 steps is refused: the step is set by " + e.step_keys() +
                         " (check those values, or pass --allow-long to run it anyway)");
    return os.str();
}

}  // namespace seisph::cli
