// libFuzzer target: the checkpoint readers. Each input is applied as edits to a valid engine
// state (tests/data/checkpoint_case.toml after a few steps: two stages, fixity base, free-field
// columns with their own plugin state, monitors), which Engine::load_state must then accept or
// refuse with an InputError:
//   byte 0, bit 0 set: truncate the state to (bytes 1-4, little-endian) modulo its length;
//   then groups of 5 bytes: a little-endian u32 offset (modulo the length) and the byte to put
//   there; what is left (under 5 bytes) is appended.
// The raw input is also handed to read_checkpoint as a file (magic, version, size, CRC checks).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_cases.hpp"
#include "seisph/case.hpp"
#include "seisph/checkpoint.hpp"
#include "seisph/engine.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

namespace {
using seisph::fuzz::registry;

const std::string& case_text() {
    static const std::string text = seisph::fuzz::source_file("tests/data/checkpoint_case.toml");
    return text;
}

std::unique_ptr<seisph::Engine> fresh_engine() {
    return std::make_unique<seisph::Engine>(
        seisph::parse_case(case_text(), "checkpoint_case.toml", {}, registry()), registry());
}

const std::vector<std::uint8_t>& valid_state() {
    static const std::vector<std::uint8_t> state = [] {
        auto e = fresh_engine();
        e->begin_stage(0);
        for (int k = 0; k < 5; ++k) e->step();
        std::vector<std::uint8_t> out;
        e->save_state(out);
        return out;
    }();
    return state;
}

std::uint32_t u32(const std::uint8_t* p) {
    return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
           static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    (void)valid_state();
    // The unedited state must load: otherwise every input below would only test refusals.
    fresh_engine()->load_state(valid_state());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // 1. read_checkpoint on the raw bytes.
    {
        static const int fd = memfd_create("seisph-fuzz-ck", 0);
        if (fd < 0 || ftruncate(fd, 0) != 0 ||
            pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
            std::abort();
        try {
            (void)seisph::read_checkpoint("/proc/self/fd/" + std::to_string(fd));
        } catch (const seisph::InputError&) {
        }
    }
    // 2. Engine::load_state on an edited valid state.
    std::vector<std::uint8_t> state = valid_state();
    std::size_t pos = 0;
    if (size >= 5 && (data[0] & 1)) {
        state.resize(u32(data + 1) % state.size());
        pos = 5;
    } else if (size >= 1) {
        pos = 1;
    }
    for (; pos + 5 <= size && !state.empty(); pos += 5)
        state[u32(data + pos) % state.size()] = data[pos + 4];
    state.insert(state.end(), data + pos, data + size);
    auto e = fresh_engine();
    try {
        e->load_state(state);
    } catch (const seisph::InputError&) {
    }
    return 0;
}
