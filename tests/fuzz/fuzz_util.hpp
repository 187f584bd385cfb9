// Shared by the motion-reader fuzz targets: the readers take a path, so each input is written
// to an in-memory file (memfd) that the reader opens as /proc/self/fd/N.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "seisph/errors.hpp"
#include "seisph/motion.hpp"

namespace seisph::fuzz {

inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size) {
    static const int fd = memfd_create("seisph-fuzz", 0);
    if (fd < 0) std::abort();
    if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
        std::abort();
    return "/proc/self/fd/" + std::to_string(fd);
}

/// What the record plugin does with a series once it is read: baseline correction, scaling,
/// integration and sampling. InputError is the expected outcome for bad data; anything else
/// escaping (or a sanitizer report) is a finding.
inline void process(motion::Series s) {
    if (s.x.empty() || !(s.dt > 0)) std::abort();  // the readers promise a usable series
    motion::Correction c;
    try {
        motion::correct(s.x, s.dt, c);
    } catch (const InputError&) {
        return;
    }
    motion::scale_to_peak(s.x, 2.5);
    const motion::Track track{motion::integrate(s), 0.0, 0};
    const double end = track.k.duration();
    for (double t : {-1.0, 0.0, 0.5 * end, end, end + 1.0}) (void)track.at(t);
}

}  // namespace seisph::fuzz
