// libFuzzer target: the readers `seisph post` uses on a finished run, read_particles_csv
// (particles/final.csv) and read_monitors_csv (monitors.csv), for the case
// tests/data/post_slope.toml. The first byte picks the reader (even: particles, odd:
// monitors); the rest is the file. Bad files must end in an InputError; a particles file that
// reads must give columns of one length.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_cases.hpp"
#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/post.hpp"
#include "seisph/registry.hpp"

namespace {
const seisph::Case& the_case() {
    static const seisph::Case* c = [] {
        return new seisph::Case(
            seisph::parse_case(seisph::fuzz::source_file("tests/data/post_slope.toml"),
                               "post_slope.toml", {}, seisph::fuzz::registry()));
    }();
    return *c;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    (void)the_case();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static const int fd = memfd_create("seisph-fuzz-csv", 0);
    if (fd < 0 || ftruncate(fd, 0) != 0 ||
        pwrite(fd, data + 1, size - 1, 0) != static_cast<ssize_t>(size - 1))
        std::abort();
    const std::string file = "/proc/self/fd/" + std::to_string(fd);
    try {
        if (data[0] % 2 == 0) {
            const seisph::PostParticles p = seisph::read_particles_csv(file, the_case());
            for (int d = 0; d < seisph::kDim; ++d)
                if (p.pos[d].size() != p.size() || p.u[d].size() != p.size()) std::abort();
            if (p.mass.size() != p.size() || p.stress[0].size() != p.size()) std::abort();
        } else {
            seisph::MonitorSeries base;
            (void)seisph::read_monitors_csv(file, the_case(), base);
        }
    } catch (const seisph::InputError&) {
    }
    return 0;
}
