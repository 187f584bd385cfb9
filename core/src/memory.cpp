#include "seisph/memory.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "seisph/errors.hpp"
#include "seisph/geometry.hpp"

namespace seisph {

std::string format_bytes(double bytes) {
    static const char* const unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int k = 0;
    while (bytes >= 1024 && k < 6) bytes /= 1024, ++k;
    std::ostringstream os;
    os.precision(3);
    os << bytes << " " << unit[k];
    return os.str();
}

std::string MemoryEstimate::describe() const {
    std::ostringstream os;
    os.precision(3);
    os << "about " << format_bytes(bytes) << " (" << soil << " soil + " << boundary
       << " boundary particles at about " << format_bytes(kPeakBytesPerParticle)
       << " each at their peak, and " << format_bytes(kBaseBytes) << " for the process)";
    return os.str();
}

MemoryEstimate estimate_memory(const Case& c) {
    MemoryEstimate m;
    const double cell = std::pow(c.dx, kDim);
    Vec lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    for (const auto& b : c.bodies) {
        m.soil += std::round(std::abs(polygon_area(b.polygon)) / cell);
        for (const auto& p : b.polygon)
            for (int d = 0; d < kDim; ++d)
                lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    }
    // Each boundary: at most a shell of layers covering the kernel support around the bodies'
    // bounding box, i.e. the lattice points of the box grown by that thickness on every side,
    // less the box's own (in 2D perimeter/dx x layers + 4 layers^2; in 3D the six faces, the
    // twelve edges and the eight corners of a surface, not a perimeter).
    if (!c.bodies.empty()) {
        const double layers = std::ceil(2.0 * c.h() / c.dx) + 1;
        double shell = 0;
        if constexpr (kDim == 2) {
            double perimeter = 0;
            for (int d = 0; d < kDim; ++d) perimeter += 2 * (hi[d] - lo[d]);
            shell = std::ceil(perimeter / c.dx + 4 * layers) * layers;
        } else {
            double inner = 1, outer = 1;
            for (int d = 0; d < kDim; ++d) {
                const double n = (hi[d] - lo[d]) / c.dx;
                inner *= n, outer *= n + 2 * layers;
            }
            shell = std::ceil(outer - inner);
        }
        m.boundary = static_cast<double>(c.boundaries.size()) * shell;
    }
    m.bytes = (m.soil + m.boundary) * kPeakBytesPerParticle + kBaseBytes;
    return m;
}

namespace {
// A number of bytes from a /proc or /sys file ("max" or unreadable: none).
std::optional<double> read_bytes(const std::string& path) {
    std::ifstream in(path);
    std::string s;
    if (!(in >> s) || s == "max") return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || !(v >= 0)) return std::nullopt;
    return v;
}

// A "Key:   N kB" line of /proc/meminfo or /proc/self/status.
std::optional<double> proc_kb(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(key + ":", 0) == 0) {
            std::istringstream is(line.substr(key.size() + 1));
            double kb = 0;
            if (is >> kb) return kb * 1024;
        }
    return std::nullopt;
}

// The cgroup (v2: "0::/path"; v1: the memory controller's line) of this process.
std::string cgroup_path(bool v2) {
    std::ifstream in("/proc/self/cgroup");
    for (std::string line; std::getline(in, line);) {
        const auto a = line.find(':'), b = line.find(':', a + 1);
        if (a == std::string::npos || b == std::string::npos) continue;
        const std::string ctl = line.substr(a + 1, b - a - 1);
        if (v2 ? ctl.empty() : ctl.find("memory") != std::string::npos) return line.substr(b + 1);
    }
    return "/";
}
}  // namespace

MemoryLimit available_memory(std::optional<double> max_memory) {
    MemoryLimit m{std::numeric_limits<double>::infinity(), "nothing"};
    const auto consider = [&](std::optional<double> v, const std::string& source) {
        if (v && *v < m.bytes) m.bytes = std::max(0.0, *v), m.source = source;
    };
    consider(proc_kb("/proc/meminfo", "MemAvailable"), "MemAvailable in /proc/meminfo");
    // cgroup v2, this process's group and the root's view of it
    for (const std::string& dir :
         {"/sys/fs/cgroup" + cgroup_path(true), std::string("/sys/fs/cgroup")}) {
        const auto limit = read_bytes(dir + "/memory.max");
        if (!limit) continue;
        const double used = read_bytes(dir + "/memory.current").value_or(0);
        consider(*limit - used, "the cgroup limit (" + dir + "/memory.max, less memory.current)");
    }
    // cgroup v1
    for (const std::string& dir :
         {"/sys/fs/cgroup/memory" + cgroup_path(false), std::string("/sys/fs/cgroup/memory")}) {
        const auto limit = read_bytes(dir + "/memory.limit_in_bytes");
        if (!limit || *limit >= 1e18) continue;  // "unlimited" is a huge number in v1
        const double used = read_bytes(dir + "/memory.usage_in_bytes").value_or(0);
        consider(*limit - used, "the cgroup limit (" + dir + "/memory.limit_in_bytes, less usage)");
    }
    // ulimit -v / -d, less what is mapped already
    for (const auto& [res, name, key] :
         {std::tuple{RLIMIT_AS, "ulimit -v (RLIMIT_AS)", "VmSize"},
          std::tuple{RLIMIT_DATA, "ulimit -d (RLIMIT_DATA)", "VmData"}}) {
        rlimit rl{};
        if (getrlimit(res, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) continue;
        const double used = proc_kb("/proc/self/status", key).value_or(0);
        consider(static_cast<double>(rl.rlim_cur) - used,
                 std::string(name) + ", less what is mapped");
    }
    if (max_memory) consider(*max_memory, "--max-memory");
    return m;
}

double parse_memory_size(const std::string& text, const std::string& what) {
    const auto bad = [&] {
        return InputError(what + " = \"" + text +
                          "\": expected a size in bytes, e.g. 4G, 512M, 1.5GiB or 2e9 (K, M, G, T "
                          "are powers of 1024), greater than 0");
    };
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || !std::isfinite(v) || !(v > 0)) throw bad();
    std::string unit(end);
    std::transform(unit.begin(), unit.end(), unit.begin(),
                   [](unsigned char ch) { return std::toupper(ch); });
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();  // "GB", "GIB" -> "G", "GI"
    if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
    static const std::string units = "KMGTP";
    double f = 1;
    if (unit.empty() || unit == "B") {
    } else if (unit.size() == 1 && units.find(unit[0]) != std::string::npos) {
        f = std::pow(1024.0, static_cast<double>(units.find(unit[0]) + 1));
    } else {
        throw bad();
    }
    return v * f;
}

std::string check_memory(const Case& c, std::optional<double> max_memory) {
    const MemoryEstimate e = estimate_memory(c);
    const MemoryLimit lim = available_memory(max_memory);
    if (e.bytes > lim.bytes) {
        std::ostringstream os;
        os << "case " << c.name << " needs " << e.describe()
           << " at discretisation.spacing = " << c.dx << " m, more than the "
           << format_bytes(lim.bytes) << " available (" << lim.source
           << "); nothing was allocated: enlarge discretisation.spacing (the count goes as "
              "1/dx^"
           << kDim << ") or shrink the bodies, or free memory";
        if (max_memory) os << " or raise --max-memory";
        throw InputError(os.str());
    }
    return "memory: " + e.describe() + "; " + format_bytes(lim.bytes) + " available (" +
           lim.source + ")";
}

}  // namespace seisph
