// seisph describe: every core key of a case file, from the declarations the parser reads them
// through (core/src/schema.cpp). The plugins' keys: seisph plugins --describe NAME.
#include <iostream>

#include "cli.hpp"
#include "seisph/errors.hpp"
#include "seisph/schema.hpp"

namespace seisph::cli {
namespace {

int cmd_describe(const std::vector<std::string>& args) {
    std::vector<std::string> only;
    bool json = false, markdown = false;
    int dimension = kDim;
    po::options_description opts("describe");
    opts.add_options()("section", po::value(&only)->composing(),
                       "sections to list (a prefix: stages, post, ...)")(
        "json", po::bool_switch(&json), "JSON")("markdown", po::bool_switch(&markdown),
                                                "markdown tables (README's key reference)")(
        "dimension", po::value(&dimension), "the keys of this dimension's core (2 or 3)");
    po::positional_options_description pos;
    pos.add("section", -1);
    parse(args, opts, pos);
    if (json && markdown) throw InputError("--json and --markdown: choose one");
    if (dimension != 2 && dimension != 3)
        throw InputError("--dimension " + std::to_string(dimension) + ": must be 2 or 3");
    if (dimension != kDim)  // list lengths and the default gravity differ: the other core's
        throw DimensionError(dimension, "describe --dimension " + std::to_string(dimension) +
                                            ": this is the " + std::to_string(kDim) + "D core");
    for (const auto& o : only) {
        bool found = false;
        std::string valid;
        for (const auto& s : schema::sections()) {
            found = found || s.path.compare(0, o.size(), o) == 0;
            if (s.path.find('.') == std::string::npos && s.path.find('[') == std::string::npos)
                valid.append(valid.empty() ? "" : ", ").append(s.path);
        }
        if (!found)
            throw InputError("describe " + o + ": no core section starts with \"" + o +
                             "\"; sections: " + valid +
                             ", materials, stages, bodies, "
                             "boundaries, ground_motions, monitors (a plugin's keys: seisph "
                             "plugins --describe NAME)");
    }
    std::cout << (json       ? schema::describe_json(only)
                  : markdown ? schema::describe_markdown(only)
                             : schema::describe_text(only));
    return kExitOk;
}

}  // namespace
SEISPH_COMMAND("describe", 35,
               "describe [SECTION...] [--markdown | --json] [--dimension 2|3]\n"
               "                                       every core key of a case file: type, unit, "
               "default, valid values",
               cmd_describe);
}  // namespace seisph::cli
