// libFuzzer target: seisph::parse_case (case.hpp) on arbitrary text, with the build's plugins
// on the search path, so that model, boundary and ground-motion tables are validated against
// the real parameter declarations. Bad input must end in an InputError (exit code 2); any
// other exception, a crash or a sanitizer report is a finding. Lines "#--set KEY=VALUE" (TOML
// comments) become command-line overrides, so that --set is fuzzed along with the file. A case
// that validates must print a resolved form that validates again (resolved.toml re-runs).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "fuzz_cases.hpp"
#include "seisph/case.hpp"
#include "seisph/errors.hpp"
#include "seisph/registry.hpp"

using seisph::fuzz::registry;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    registry();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<seisph::Override> overrides;
    std::istringstream lines(text);
    for (std::string l; std::getline(lines, l);)
        if (l.rfind("#--set ", 0) == 0) {
            const auto eq = l.find('=');
            if (eq != std::string::npos && eq > 7)
                overrides.push_back({l.substr(7, eq - 7), l.substr(eq + 1)});
        }
    std::string resolved;
    try {
        resolved = seisph::parse_case(text, "fuzz.toml", overrides, registry()).resolved_toml;
    } catch (const seisph::InputError&) {
        return 0;
    }
    try {
        (void)seisph::parse_case(resolved, "resolved.toml", {}, registry());
    } catch (const seisph::InputError& e) {
        std::fprintf(stderr, "the resolved case does not validate again: %s\n%s\n", e.what(),
                     resolved.c_str());
        std::abort();
    }
    return 0;
}
