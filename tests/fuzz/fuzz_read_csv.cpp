// libFuzzer target: seisph::motion::read_csv (motion.hpp) on arbitrary bytes, then the record
// plugin's processing of what it accepts. Bad data must end in an InputError.
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace seisph;
    const auto file = fuzz::as_file(data, size);
    motion::Series s;
    try {
        s = motion::read_csv(file, size % 3 == 0   ? motion::Units::g
                                   : size % 3 == 1 ? motion::Units::m_s2
                                                   : motion::Units::gal);
    } catch (const InputError&) {
        return 0;
    }
    fuzz::process(std::move(s));
    return 0;
}
