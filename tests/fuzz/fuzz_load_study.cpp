// libFuzzer target: seisph::load_study (sweep.hpp), the study-file reader of `seisph sweep`,
// on arbitrary text. The study sits in a scratch directory beside base.toml (a copy of
// tests/data/tiny.toml), so `base = "base.toml"` resolves and the axes, levels, [study.set]
// and [quick] tables are checked against a real base case. Odd-length inputs apply [quick].
// Bad input must end in an InputError; a study that loads must have cases with unique names.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "seisph/errors.hpp"
#include "seisph/sweep.hpp"

namespace fs = std::filesystem;

namespace {
const fs::path& scratch() {
    static const fs::path dir = [] {
        const fs::path d =
            fs::temp_directory_path() / ("seisph-fuzz-study-" + std::to_string(getpid()));
        fs::create_directories(d);
        fs::copy_file(SEISPH_FUZZ_SOURCE_DIR "/tests/data/tiny.toml", d / "base.toml",
                      fs::copy_options::overwrite_existing);
        return d;
    }();
    return dir;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    (void)scratch();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const fs::path file = scratch() / "study.toml";
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        const seisph::Study s = seisph::load_study(file, size % 2 == 1, {});
        std::set<std::string> names;
        for (const auto& c : s.cases)
            if (!names.insert(c.name).second)
                std::abort();  // two cases would share a run directory
    } catch (const seisph::InputError&) {
    }
    return 0;
}
