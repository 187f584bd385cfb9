// Memory of a case before anything is allocated (issue 20 item 6): an estimate from the lattice
// (bodies' areas over dx^kDim, boundary layers along their bounding boxes) and the bytes a
// particle costs at its peak, against what the process may use (MemAvailable, the cgroup's
// limit, ulimit -v, --max-memory).
#pragma once

#include <optional>
#include <string>

#include "seisph/case.hpp"

namespace seisph {

/// Peak resident bytes per particle of a run (fields, neighbour lists, the two last-good-state
/// copies, the output buffers): 1.6 KB measured for a linear elastic 2D case, rounded up for
/// the plastic models' extra fields.
inline constexpr double kPeakBytesPerParticle = 2048;
/// The process's own floor (libraries, plugins, buffers): measured at about 40 MB.
inline constexpr double kBaseBytes = 64.0 * 1024 * 1024;

struct MemoryEstimate {
    double soil = 0, boundary = 0;  ///< particles
    double bytes = 0;
    std::string describe() const;  ///< "about 1.9 GiB (N soil + M boundary particles at ...)"
};
MemoryEstimate estimate_memory(const Case& c);

struct MemoryLimit {
    double bytes = 0;    ///< +inf when nothing limits it
    std::string source;  ///< what sets it, e.g. "MemAvailable in /proc/meminfo"
};
/// The least of: MemAvailable, the cgroup's limit less its usage (v2 or v1), ulimit -v and
/// ulimit -d less what the process maps already, and `max_memory` when given.
MemoryLimit available_memory(std::optional<double> max_memory = std::nullopt);

/// "4G", "512M", "1.5GiB", "2e9" (bytes; K, M, G, T are powers of 1024). InputError naming
/// `what` on anything else.
double parse_memory_size(const std::string& text, const std::string& what);
/// Bytes in KiB / MiB / GiB / TiB, 3 significant digits.
std::string format_bytes(double bytes);

/// InputError (exit 2) printing the estimate when it exceeds available_memory(max_memory).
/// Returns the estimate's line otherwise.
std::string check_memory(const Case& c, std::optional<double> max_memory);

}  // namespace seisph
