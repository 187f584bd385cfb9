// libFuzzer target: seisph::parse_json_text and json_top_string (json.hpp), the reader of
// summary.json for `seisph post` and `seisph sweep`. Bad text must end in an InputError; text
// that parses must dump to a text that parses again to the same dump (the reader reads what
// the writer writes).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "seisph/errors.hpp"
#include "seisph/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)seisph::json_top_string(text, "status");
    } catch (const seisph::InputError&) {
    }
    seisph::Json j;
    try {
        j = seisph::parse_json_text(text, "fuzz.json");
    } catch (const seisph::InputError&) {
        return 0;
    }
    const std::string once = j.dump();
    std::string twice;
    try {
        twice = seisph::parse_json_text(once, "dumped.json").dump();
    } catch (const seisph::InputError& e) {
        std::fprintf(stderr, "the writer's text does not read back: %s\n%s\n", e.what(),
                     once.c_str());
        std::abort();
    }
    if (twice != once) {
        std::fprintf(stderr, "dump -> parse -> dump changed the text:\n%s\n%s\n", once.c_str(),
                     twice.c_str());
        std::abort();
    }
    (void)j.number_at("metrics.slip_surface.iou");
    return 0;
}
